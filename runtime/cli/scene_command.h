// `holocast scene SCENE [--time T] [--animation NAME|INDEX|all] [--loop] [--json]`: what a scene
// holds and how it is posed at time T (nodes' world transforms, mesh instances' world bounds,
// animations, lights, cameras), and which of the engine's stages it needs.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace holocast::cli {

struct SceneOptions {
  std::string scene;
  std::string time = "0s";  // a duration (cgh::parseDuration)
  std::string animation;    // "" (animation 0), "all", an index or a name
  bool loop = false;
  bool json = false;
  std::string camera;       // --camera, as render takes it
  std::string bake;         // --bake OUT.gltf: write the posed scene as a static glTF

};

CLI::App* addSceneCommand(CLI::App& app, SceneOptions& options);
int runSceneCommand(const SceneOptions& options);

}  // namespace holocast::cli
