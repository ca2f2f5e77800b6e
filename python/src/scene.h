// holocast.Scene: an imported glTF scene and how it is to be placed and posed (the CLI's --fit,
// --camera, --time, --animation, --loop), with the node offsets a Python loop sets.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "holocast/cgh/scene.h"
#include "options.h"

namespace holocast::python {

// The node offsets, shared with the streams of the scene: set from Python, read by a stream's
// posing thread (anim::AnimatedScene::setNodeOffset there), so under a mutex.
struct NodeOffsets {
  std::mutex mutex;
  std::vector<glm::dmat4> offsets;  // per Scene::nodes index; empty: none set
  uint64_t version = 0;             // bumped by every change
};

struct Scene {
  std::string path;
  std::shared_ptr<const cgh::Scene> scene;
  std::string fit, camera;  // the CLI's texts; "" when not given
  double time = 0;          // seconds
  std::string animation;    // the --animation text ("" the default)
  bool loop = false;
  std::shared_ptr<NodeOffsets> offsets = std::make_shared<NodeOffsets>();

  // The offsets now, empty when none differs from the identity.
  std::vector<glm::dmat4> offsetsSnapshot() const;
  // The placement and pose options every render and stream of the scene carries.
  void addOptions(OptionArgs& args) const;
};

}  // namespace holocast::python
