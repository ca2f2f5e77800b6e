// Which animations of a scene play: all, one by name or index, or by default every animation
// when they move different nodes (as Blender exports one action per object) and otherwise
// animation 0, as glTF viewers do.
//
// Contract: parse() reads the text of `--animation`: "" -> the default, "all", a decimal index,
// a comma-separated list of indices and names (several at once, applied in that order; a
// later animation wins where two drive the same target), otherwise a name. select() resolves it against a scene: the indices into Scene::animations to
// apply, in that order (empty for a scene without animations, by default or with "all"); an
// unknown name or an index out of range throws holocast::Error(Usage) naming the option.
// Thread safety: plain data; select() only reads the scene.
#pragma once

#include <string>
#include <vector>

#include "holocast/cgh/scene.h"

namespace holocast::anim {

struct AnimationSelection {
  enum class Kind { Default, All, Index, Name, List };
  Kind kind = Kind::Default;
  int index = -1;     // Kind::Index
  std::string name;   // Kind::Name
  std::vector<AnimationSelection> items;  // Kind::List: each an Index or a Name
  bool loop = false;  // wrap t into each animation's duration (see animation_sampler.h)

  static AnimationSelection parse(const std::string& text);
};

std::vector<int> selectAnimations(const cgh::Scene& scene, const AnimationSelection& selection);

// For the default selection of a scene with several animations, one line that says what plays
// and why: all of them (they target disjoint nodes), or animation 0 with the names of the others
// and the option that plays them all. Empty for any other selection or scene.
std::string defaultSelectionNote(const cgh::Scene& scene, const AnimationSelection& selection);

}  // namespace holocast::anim
