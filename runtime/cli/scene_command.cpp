#include "holocast/anim/bake_pose.h"
#include "holocast/anim/scene_posing.h"
#include "holocast/runtime/cli/scene_command.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <vector>

#include "holocast/anim/animation_selection.h"
#include "holocast/anim/animated_scene.h"
#include "holocast/anim/pose.h"
#include "holocast/anim/deform.h"
#include "holocast/cgh/scene_geometry.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/gltf_import.h"
#include "holocast/cgh/units.h"
#include "holocast/cgh/scene_builder.h"

namespace holocast::cli {

namespace {

using json = nlohmann::json;

const char* pathName(cgh::AnimationPath path) {
  switch (path) {
    case cgh::AnimationPath::Translation:
      return "translation";
    case cgh::AnimationPath::Rotation:
      return "rotation";
    case cgh::AnimationPath::Scale:
      return "scale";
    case cgh::AnimationPath::Weights:
      return "weights";
  }
  return "?";
}

const char* interpolationName(cgh::Interpolation interpolation) {
  switch (interpolation) {
    case cgh::Interpolation::Step:
      return "STEP";
    case cgh::Interpolation::Linear:
      return "LINEAR";
    case cgh::Interpolation::CubicSpline:
      return "CUBICSPLINE";
  }
  return "?";
}

// Column-major, as glTF writes node.matrix.
json matrixJson(const glm::dmat4& m) {
  json a = json::array();
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) a.push_back(m[c][r]);
  return a;
}

json vecJson(const glm::dvec3& v) { return json::array({v.x, v.y, v.z}); }

// The world-space bounds of a mesh instance as posed (skinned and morphed).
bool instanceBounds(const cgh::Scene& scene, const cgh::Node& node, glm::dvec3* lo,
                    glm::dvec3* hi) {
  const cgh::Mesh& mesh = scene.meshes[size_t(node.mesh)];
  std::vector<glm::dmat4> joints;
  if (node.skin >= 0) {
    joints.resize(scene.skins[size_t(node.skin)].joints.size());
    anim::skinJointMatrices(scene, scene.skins[size_t(node.skin)], joints);
  }
  const glm::dmat4 toWorld = node.skin >= 0 ? glm::dmat4(1.0) : node.world;
  const double inf = std::numeric_limits<double>::infinity();
  *lo = glm::dvec3(inf);
  *hi = glm::dvec3(-inf);
  bool any = false;
  for (const cgh::Primitive& p : mesh.primitives) {
    std::vector<glm::vec3> positions(p.positions.size());
    anim::deformPrimitive(p, node.weights, joints, positions, {});
    for (uint32_t index : p.indices) {  // the vertices that triangles use
      const glm::dvec3 w = glm::dvec3(toWorld * glm::dvec4(glm::dvec3(positions[index]), 1.0));
      *lo = glm::min(*lo, w);
      *hi = glm::max(*hi, w);
      any = true;
    }
  }
  return any;
}

json sceneJson(const cgh::Scene& scene, double time, const std::vector<int>& playing,
               bool loop, const anim::SceneStages& s) {
  json nodes = json::array();
  for (const cgh::Node& node : scene.nodes) {
    json n = {{"index", node.gltfIndex}, {"name", node.name}, {"world", matrixJson(node.world)}};
    n["parent"] = node.parent >= 0 ? json(scene.nodes[size_t(node.parent)].gltfIndex) : json();
    if (node.mesh >= 0) n["mesh"] = node.mesh;
    if (node.camera >= 0) n["camera"] = node.camera;
    if (node.skin >= 0) n["skin"] = node.skin;
    if (node.mesh >= 0 && scene.meshes[size_t(node.mesh)].morphTargets > 0) n["weights"] = node.weights;
    nodes.push_back(std::move(n));
  }

  json animations = json::array();
  for (size_t a = 0; a < scene.animations.size(); ++a) {
    const cgh::Animation& animation = scene.animations[a];
    json channels = json::array();
    for (const cgh::AnimationChannel& c : animation.channels) {
      const cgh::AnimationSampler& s = animation.samplers[size_t(c.sampler)];
      channels.push_back({{"node", c.gltfNode},
                          {"in_scene", c.node >= 0},
                          {"path", pathName(c.path)},
                          {"interpolation", interpolationName(s.interpolation)},
                          {"keys", s.times.size()},
                          {"start_s", double(s.times.front())},
                          {"end_s", double(s.times.back())}});
    }
    const bool plays = std::find(playing.begin(), playing.end(), int(a)) != playing.end();
    animations.push_back({{"index", a},
                          {"name", animation.name},
                          {"duration_s", animation.duration},
                          {"playing", plays},
                          {"channels", std::move(channels)}});
  }

  json meshes = json::array();
  for (size_t m = 0; m < scene.meshes.size(); ++m) {
    const cgh::Mesh& mesh = scene.meshes[m];
    size_t triangles = 0;
    for (const cgh::Primitive& p : mesh.primitives) triangles += p.indices.size() / 3;
    json instances = json::array();
    for (const cgh::Node& node : scene.nodes) {
      if (node.mesh != int(m)) continue;
      glm::dvec3 lo, hi;
      json instance = {{"node", node.gltfIndex}};
      if (instanceBounds(scene, node, &lo, &hi))
        instance["bounds"] = {{"min", vecJson(lo)}, {"max", vecJson(hi)}};
      else
        instance["bounds"] = json();
      instances.push_back(std::move(instance));
    }
    meshes.push_back({{"index", m},
                      {"name", mesh.name},
                      {"triangles", triangles},
                      {"morph_targets", mesh.morphTargets},
                      {"instances", std::move(instances)}});
  }

  json lights = json::array();
  for (size_t l = 0; l < scene.lights.size(); ++l) {
    const cgh::Light& light = scene.lights[l];
    json placed = json::array();
    for (const cgh::Node& node : scene.nodes) {
      if (node.light != int(l)) continue;
      placed.push_back({{"node", node.gltfIndex},
                        {"position", vecJson(glm::dvec3(node.world[3]))},
                        {"direction", vecJson(glm::normalize(-glm::dvec3(node.world[2])))}});
    }
    const char* type = light.type == cgh::LightType::Point  ? "point"
                       : light.type == cgh::LightType::Spot ? "spot"
                                                            : "directional";
    json entry = {{"name", light.name},
                  {"type", type},
                  {"color", vecJson(light.color)},
                  {"intensity", light.intensity},
                  {"range_m", light.range},
                  {"nodes", std::move(placed)}};
    if (light.type == cgh::LightType::Spot) {
      entry["inner_cone_angle_rad"] = light.innerConeAngle;
      entry["outer_cone_angle_rad"] = light.outerConeAngle;
    }
    lights.push_back(std::move(entry));
  }

  json cameras = json::array();
  for (size_t c = 0; c < scene.cameras.size(); ++c) {
    json placed = json::array();
    for (const cgh::Node& node : scene.nodes)
      if (node.camera == int(c)) placed.push_back(node.gltfIndex);
    cameras.push_back({{"name", scene.cameras[c].name},
                       {"type", scene.cameras[c].perspective ? "perspective" : "orthographic"},
                       {"nodes", std::move(placed)}});
  }

  json skins = json::array();
  for (const cgh::Skin& skin : scene.skins) {
    json joints = json::array();
    for (int j : skin.joints) joints.push_back(scene.nodes[size_t(j)].gltfIndex);
    skins.push_back({{"name", skin.name}, {"joints", std::move(joints)}});
  }
  return {{"scene", scene.sourcePath},
          {"time_s", time},
          {"loop", loop},
          {"nodes", std::move(nodes)},
          {"animations", std::move(animations)},
          {"meshes", std::move(meshes)},
          {"lights", std::move(lights)},
          {"cameras", std::move(cameras)},
          {"skins", std::move(skins)},
          {"stages",
           {{"animation", s.animation},
            {"skinning", s.skinning},
            {"morphing", s.morphing},
            {"morph_animation", s.morphAnimation},
            {"moving_frame", s.movingFrame},
            {"moving_lights", s.movingLights},
            {"refit", s.refit},
            {"textures", s.textures},
            {"point_lights", s.pointLights},
            {"spot_lights", s.spotLights}}},
          {"warnings", scene.warnings}};
}

void printSummary(const json& j) {
  std::printf("scene: %s at %g s%s\n", j["scene"].get<std::string>().c_str(),
              j["time_s"].get<double>(), j["loop"].get<bool>() ? " (looping)" : "");
  size_t instances = 0, triangles = 0;
  for (const json& m : j["meshes"]) {
    instances += m["instances"].size();
    triangles += m["triangles"].get<size_t>() * m["instances"].size();
  }
  std::printf("  %zu nodes, %zu meshes (%zu instances, %zu triangles), %zu lights, %zu cameras\n",
              j["nodes"].size(), j["meshes"].size(), instances, triangles, j["lights"].size(),
              j["cameras"].size());
  for (const json& a : j["animations"]) {
    const std::string name = a["name"].get<std::string>();
    std::printf("  animation %d%s%s: %zu channels, %.4g s%s\n", a["index"].get<int>(),
                name.empty() ? "" : " ", name.c_str(), a["channels"].size(),
                a["duration_s"].get<double>(), a["playing"].get<bool>() ? " (playing)" : "");
  }
  std::string used;
  for (const auto& [stage, on] : j["stages"].items())
    if (on.get<bool>()) used += (used.empty() ? "" : ", ") + stage;
  std::printf("  stages: %s\n", used.empty() ? "none beyond the static render" : used.c_str());
}

}  // namespace

CLI::App* addSceneCommand(CLI::App& app, SceneOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "scene",
      "Describe a glTF scene posed at a time: nodes, meshes, animations, lights, cameras "
      "and the stages it uses");
  cmd->add_option("scene", o.scene, "Scene file (.gltf or .glb)")->required();
  cmd->add_option("--time", o.time, "Time to pose the scene at, a duration (default 0s)");
  cmd->add_option("--animation", o.animation,
                  "Animation to play: a name, an index, a list or all (default: all when they move different nodes, else animation 0)");
  cmd->add_flag("--loop", o.loop, "Wrap the time into each animation's duration");
  cmd->add_option("--camera", o.camera,
                  "Camera node that sets the hologram frame (for the stage flags), as render takes it");
  cmd->add_option("--bake", o.bake,
                  "Write the scene posed at --time as a static .gltf (posed vertices, rest pose "
                  "kept in _REST_POSITION)");
  cmd->add_flag("--json", o.json, "Print JSON");
  return cmd;
}

int runSceneCommand(const SceneOptions& o) {
  const double time = cgh::parseDuration(o.time, "--time");
  anim::AnimationSelection selection = anim::AnimationSelection::parse(o.animation);
  selection.loop = o.loop;
  cgh::Scene scene = cgh::importGltf(o.scene);
  const std::vector<int> playing = anim::selectAnimations(scene, selection);
  anim::poseScene(scene, time, selection);
  // The stages the engine would run for this scene; the frame camera as a render would pick it.
  anim::PlacementOptions placement;
  placement.cameraName = o.camera;
  const int frameCamera = anim::buildSceneGeometry(scene, placement).frameCamera;
  json j = sceneJson(scene, time, playing, o.loop, anim::sceneStages(scene, playing, frameCamera));
  const std::string note = anim::defaultSelectionNote(scene, selection);
  if (!note.empty()) j["animation_note"] = note;
  if (!o.bake.empty()) {
    cgh::GltfBuilder builder;
    anim::bakePose(scene, builder);
    builder.write(o.bake);
  }
  if (o.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    for (const std::string& w : scene.warnings)
      std::fprintf(stderr, "holocast: warning: %s: %s\n", o.scene.c_str(), w.c_str());
    if (!note.empty())
      std::fprintf(stderr, "holocast: %s: %s\n", o.scene.c_str(), note.c_str());
    printSummary(j);
  }
  return 0;
}

}  // namespace holocast::cli
