#include "holocast/anim/animation_selection.h"

#include <algorithm>
#include <cctype>

#include "holocast/cgh/error.h"

namespace holocast::anim {

AnimationSelection AnimationSelection::parse(const std::string& text) {
  AnimationSelection selection;
  if (text.empty()) return selection;
  if (text == "all") {
    selection.kind = Kind::All;
    return selection;
  }
  if (text.find(',') != std::string::npos) {
    selection.kind = Kind::List;
    size_t start = 0;
    while (true) {
      const size_t comma = text.find(',', start);
      const std::string item = text.substr(start, comma == std::string::npos ? comma : comma - start);
      if (item.empty() || item == "all")
        throwUsage("--animation: '" + text + "' is not a list of animation names or indices");
      selection.items.push_back(parse(item));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    return selection;
  }
  const bool digits = text.size() <= 9 && std::all_of(text.begin(), text.end(), [](char c) {
                        return std::isdigit(static_cast<unsigned char>(c)) != 0;
                      });
  if (digits) {
    selection.kind = Kind::Index;
    selection.index = std::stoi(text);
  } else {
    selection.kind = Kind::Name;
    selection.name = text;
  }
  return selection;
}

namespace {

// Do the scene's animations target pairwise disjoint sets of nodes?
bool animationsDisjoint(const cgh::Scene& scene) {
  std::vector<int> owner(scene.nodes.size(), -1);
  for (size_t a = 0; a < scene.animations.size(); ++a)
    for (const cgh::AnimationChannel& channel : scene.animations[a].channels) {
      if (channel.node < 0 || size_t(channel.node) >= owner.size()) continue;
      int& o = owner[size_t(channel.node)];
      if (o >= 0 && o != int(a)) return false;
      o = int(a);
    }
  return true;
}

std::string animationNames(const cgh::Scene& scene) {
  std::string names;
  for (size_t a = 0; a < scene.animations.size(); ++a) {
    const std::string& name = scene.animations[a].name;
    names += (a ? ", " : "") + (name.empty() ? std::to_string(a) : "'" + name + "'");
  }
  return names;
}

}  // namespace

std::string defaultSelectionNote(const cgh::Scene& scene, const AnimationSelection& selection) {
  const size_t count = scene.animations.size();
  if (selection.kind != AnimationSelection::Kind::Default || count < 2) return {};
  if (animationsDisjoint(scene))
    return "playing all " + std::to_string(count) + " animations (" + animationNames(scene) +
           "): they move different nodes";
  return "playing animation 0 of " + std::to_string(count) + " (" + animationNames(scene) +
         "), which move some of the same nodes; --animation all plays them all, a later one "
         "winning where two drive the same target";
}

std::vector<int> selectAnimations(const cgh::Scene& scene,
                                  const AnimationSelection& selection) {
  const int count = int(scene.animations.size());
  std::vector<int> chosen;
  switch (selection.kind) {
    case AnimationSelection::Kind::Default:
      // One action per object (Blender's export): they can only all be meant to play.
      if (count > 1 && animationsDisjoint(scene))
        for (int i = 0; i < count; ++i) chosen.push_back(i);
      else if (count > 0)
        chosen.push_back(0);
      break;
    case AnimationSelection::Kind::All:
      for (int i = 0; i < count; ++i) chosen.push_back(i);
      break;
    case AnimationSelection::Kind::Index:
      if (selection.index < 0 || selection.index >= count)
        throwUsage("--animation: " + std::to_string(selection.index) +
                   " is not an animation index (the scene has " + std::to_string(count) +
                   " animations)");
      chosen.push_back(selection.index);
      break;
    case AnimationSelection::Kind::List:
      for (const AnimationSelection& item : selection.items)
        for (int i : selectAnimations(scene, item))
          if (std::find(chosen.begin(), chosen.end(), i) == chosen.end()) chosen.push_back(i);
      break;
    case AnimationSelection::Kind::Name: {
      for (int i = 0; i < count && chosen.empty(); ++i)
        if (scene.animations[size_t(i)].name == selection.name) chosen.push_back(i);
      if (chosen.empty()) {
        std::string names;
        for (const cgh::Animation& a : scene.animations)
          if (!a.name.empty()) names += (names.empty() ? "" : ", ") + a.name;
        throwUsage("--animation: no animation is named '" + selection.name + "'" +
                   (names.empty() ? std::string(" (the scene's animations have no names)")
                                  : " (the scene has: " + names + ")"));
      }
      break;
    }
  }
  return chosen;
}

}  // namespace holocast::anim
