// The holocast Python module (_holocast; python/holocast/__init__.py re-exports it): the CLI's
// library, numpy arrays in and out. Every hologram option is parsed by the CLI's own option
// definitions (options.h), so a render here is the CLI's render bit for bit.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <complex>
#include <cstring>
#include <future>
#include <thread>

#include <glm/gtc/matrix_transform.hpp>

#include "holocast/anim/animated_scene.h"
#include "holocast/anim/animation_selection.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/gltf_import.h"
#include "holocast/cgh/hologram_output.h"
#include "holocast/cgh/progress.h"
#include "holocast/cgh/reconstruction.h"
#include "holocast/cgh/slm_encoding.h"
#include "holocast/cgh/slm_profile.h"
#include "holocast/cgh/units.h"
#include "holocast/gpu/propagation_pass.h"
#include "holocast/gpu/vulkan_context.h"
#include "holocast/runtime/cli/commands.h"
#include "holocast/runtime/cli/render_job.h"
#include "arrays.h"
#include "docstrings.h"
#include "options.h"
#include "scene.h"
#include "stream.h"

namespace holocast::python {

std::vector<glm::dmat4> Scene::offsetsSnapshot() const {
  std::lock_guard lock(offsets->mutex);
  for (const glm::dmat4& m : offsets->offsets)
    if (m != glm::dmat4(1.0)) return offsets->offsets;
  return {};
}

void Scene::addOptions(OptionArgs& args) const {
  if (!fit.empty()) args.text("--fit", fit);
  if (!camera.empty()) args.text("--camera", camera);
  args.duration("--time", py::float_(time));
  if (!animation.empty()) args.text("--animation", animation);
  args.flag("--loop", loop);
}

py::object jsonToPython(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

namespace {

using namespace std::chrono_literals;

// Runs f on a worker thread while this one, without the GIL, waits and every 50 ms asks Python
// whether a signal came (PyErr_CheckSignals runs the handlers only on the main thread, which
// is this one when Python called us from it). On Ctrl-C it sets *cancel, waits for f to stop
// and raises the KeyboardInterrupt; otherwise it returns f's result or rethrows its exception.
template <class F>
auto runInterruptibly(std::atomic<bool>& cancel, F&& f) -> decltype(f()) {
  using R = decltype(f());
  std::packaged_task<R()> task(std::forward<F>(f));
  std::future<R> result = task.get_future();
  std::thread worker(std::move(task));
  bool interrupted = false;
  for (;;) {
    bool ready;
    {
      py::gil_scoped_release nogil;
      ready = result.wait_for(50ms) == std::future_status::ready;
    }
    if (ready) break;
    if (PyErr_CheckSignals() != 0) {
      cancel = true;
      interrupted = true;
      py::gil_scoped_release nogil;
      result.wait();
      break;
    }
  }
  worker.join();
  if (interrupted) throw py::error_already_set();
  return result.get();
}

std::shared_ptr<Scene> loadScene(const std::string& path, const py::object& fit,
                                 const py::object& camera) {
  auto s = std::make_shared<Scene>();
  s->path = path;
  OptionArgs args;
  args.length("--fit", fit);
  if (!camera.is_none()) args.text("--camera", camera.cast<std::string>());
  cli::RenderOptions o;
  parseHologramOptions(args, o, false);
  cli::makeRequest(o, path);  // --fit's checks, before the file is read
  s->fit = o.fit;
  s->camera = o.camera;
  {
    py::gil_scoped_release nogil;
    s->scene = std::make_shared<const cgh::Scene>(cgh::importGltf(path));
  }
  return s;
}

size_t nodeIndex(const Scene& s, const py::handle& node) {
  const auto& nodes = s.scene->nodes;
  if (py::isinstance<py::int_>(node) && !py::isinstance<py::bool_>(node)) {
    const long long k = node.cast<long long>();
    if (k < 0 || size_t(k) >= nodes.size())
      throwUsage("node " + std::to_string(k) + ": " + s.path + " has " + std::to_string(nodes.size()) + " nodes");
    return size_t(k);
  }
  const std::string name = node.cast<std::string>();
  for (size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].name == name) return i;
  std::string names;
  for (const cgh::Node& n : nodes)
    if (!n.name.empty()) names += (names.empty() ? "" : ", ") + n.name;
  throwUsage("node '" + name + "': no node of that name in " + s.path + " (nodes: " + names + ")");
}

glm::dmat4 offsetMatrix(const py::handle& offset) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a =
      py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(offset);
  if (!a) throwUsage("offset: expected (x, y, z) or a 4x4 matrix");
  if (a.ndim() == 1 && a.shape(0) == 3)
    return glm::translate(glm::dmat4(1.0), glm::dvec3(a.at(0), a.at(1), a.at(2)));
  if (a.ndim() == 2 && a.shape(0) == 4 && a.shape(1) == 4) {
    glm::dmat4 m;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) m[c][r] = a.at(r, c);  // numpy rows, glm columns
    return m;
  }
  throwUsage("offset: expected (x, y, z) or a 4x4 matrix");
}

py::array_t<double> matrixArray(const glm::dmat4& m) {
  py::array_t<double> a({4, 4});
  auto v = a.mutable_unchecked<2>();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) v(r, c) = m[c][r];
  return a;
}

// The request of a render of `s` with the keyword arguments' options.
cli::RenderRequest sceneRequest(const Scene& s, OptionArgs& args) {
  s.addOptions(args);
  cli::RenderOptions o;
  parseHologramOptions(args, o, false);
  cli::RenderRequest q = cli::makeRequest(o, s.path);
  q.scene = s.scene;
  q.nodeOffsets = s.offsetsSnapshot();
  return q;
}

py::list sceneNodes(const Scene& s) {
  cgh::Scene posed = *s.scene;
  anim::poseScene(posed, s.time, anim::AnimationSelection::parse(s.animation));
  const std::vector<glm::dmat4> offsets = s.offsetsSnapshot();
  anim::applyNodeOffsets(posed, offsets);
  py::list list;
  for (size_t i = 0; i < posed.nodes.size(); ++i) {
    const cgh::Node& n = posed.nodes[i];
    py::dict d;
    d["index"] = i;
    d["name"] = n.name;
    d["parent"] = n.parent >= 0 ? py::object(py::int_(n.parent)) : py::none();
    d["mesh"] = n.mesh >= 0 ? py::object(py::int_(n.mesh)) : py::none();
    d["camera"] = n.camera >= 0 ? py::object(py::int_(n.camera)) : py::none();
    d["light"] = n.light >= 0 ? py::object(py::int_(n.light)) : py::none();
    d["skin"] = n.skin >= 0 ? py::object(py::int_(n.skin)) : py::none();
    d["gltf_index"] = n.gltfIndex;
    d["world"] = matrixArray(n.world);
    d["offset"] = matrixArray(i < offsets.size() ? offsets[i] : glm::dmat4(1.0));
    list.append(d);
  }
  return list;
}

py::list sceneAnimations(const Scene& s) {
  const std::vector<int> playing =
      anim::selectAnimations(*s.scene, anim::AnimationSelection::parse(s.animation));
  py::list list;
  for (size_t a = 0; a < s.scene->animations.size(); ++a) {
    const cgh::Animation& animation = s.scene->animations[a];
    py::dict d;
    d["index"] = a;
    d["name"] = animation.name;
    d["duration_s"] = animation.duration;
    d["channels"] = animation.channels.size();
    d["playing"] = std::find(playing.begin(), playing.end(), int(a)) != playing.end();
    list.append(d);
  }
  return list;
}

py::tuple sceneBounds(const Scene& s, const py::object& pitch, const py::object& wavelength) {
  OptionArgs args;
  args.length("--pitch", pitch);
  args.length("--wavelength", wavelength);
  const cli::RenderRequest q = sceneRequest(s, args);
  cgh::Aabb bounds;
  {
    py::gil_scoped_release nogil;
    bounds = cli::loadRenderGeometry(q).bounds;
  }
  if (bounds.empty()) return py::make_tuple(py::none(), py::none());
  py::array_t<double> lo(3), hi(3);
  for (int k = 0; k < 3; ++k) {
    lo.mutable_at(k) = bounds.min[k];
    hi.mutable_at(k) = bounds.max[k];
  }
  return py::make_tuple(lo, hi);
}

py::object render(const Scene& s, const py::object& size, const py::object& pitch,
                  const py::object& wavelength, const py::object& thetaStep,
                  const py::object& quality, const py::object& stride, const py::object& offset,
                  const py::object& seed, const py::object& phaseField, const py::object& backend,
                  const py::object& device, const py::object& slm, const py::object& source,
                  const py::object& phaseCell, const py::object& ka, const py::object& kd,
                  const py::object& kernel, bool force, bool progress, bool fullOutput) {
  OptionArgs args;
  args.pair("--size", size, 'x');
  args.length("--pitch", pitch);
  args.length("--wavelength", wavelength);
  args.angle("--theta-step", thetaStep);
  if (!quality.is_none()) args.text("--quality", quality.cast<std::string>());
  args.integer("--stride", stride);
  args.pair("--offset", offset, ',');
  args.integer("--seed", seed);
  if (!phaseField.is_none()) args.text("--phase-field", phaseField.cast<std::string>());
  if (!backend.is_none()) args.text("--backend", backend.cast<std::string>());
  if (!device.is_none()) args.text("--device", std::string(py::str(device)));
  if (!slm.is_none()) args.text("--slm", slm.cast<std::string>());
  if (!source.is_none()) args.text("--source", source.cast<std::string>());
  if (!phaseCell.is_none() && py::isinstance<py::str>(phaseCell) && phaseCell.cast<std::string>() == "auto")
    args.text("--phase-cell", "auto");
  else
    args.length("--phase-cell", phaseCell);
  args.real("--ka", ka);
  args.real("--kd", kd);
  if (!kernel.is_none()) args.text("--kernel", kernel.cast<std::string>());
  args.flag("--force", force);
  cli::RenderRequest q = sceneRequest(s, args);
  q.progress = progress && cgh::stderrIsTerminal();
  std::atomic<bool> cancel{false};
  q.cancel = &cancel;
  cli::RenderResult r = runInterruptibly(cancel, [&] { return cli::runRender(q); });
  for (const std::string& w : r.warnings)
    if (PyErr_WarnEx(PyExc_UserWarning, (s.path + ": " + w).c_str(), 1) != 0) throw py::error_already_set();
  const int width = r.width, height = r.height;
  nlohmann::json metadata;
  if (fullOutput) {
    metadata = cli::renderMetadata(q, r);
    metadata["field_hash"] = cgh::fieldHash(r.field);  // as writeHologramFiles adds it
  }
  py::array_t<std::complex<float>> field = ownedArray(std::move(r.field), {height, width});
  if (!fullOutput) return field;
  return py::make_tuple(field, jsonToPython(metadata));
}

// A 2-D complex array as the double field cgh's functions take.
cgh::ComplexField complexField(const py::array& field, double pitch, double wavelength) {
  auto a = py::array_t<std::complex<double>, py::array::c_style | py::array::forcecast>::ensure(field);
  if (!a || a.ndim() != 2) throwUsage("field: expected a 2-D complex array (H, W)");
  cgh::ComplexField f;
  f.height = int(a.shape(0));
  f.width = int(a.shape(1));
  f.pitch = pitch;
  f.wavelength = wavelength;
  f.values.assign(a.data(), a.data() + a.size());
  return f;
}

double metres(const py::handle& value, const char* option) {
  if (py::isinstance<py::str>(value)) return cgh::parseLength(value.cast<std::string>(), option);
  if (!py::isinstance<py::bool_>(value) && (py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value)))
    return value.cast<double>();
  throwUsage(std::string(option) + ": expected a length in metres (a float, or a text with its unit)");
}

py::array reconstruct(const py::array& field, const py::object& depth, const py::object& pitch,
                      const py::object& wavelength, const py::object& pupil, const py::object& eye,
                      const std::string& propagation, const py::object& device,
                      const py::object& dtype) {
  // The messages and checks of `holocast reconstruct`.
  const double p = metres(pitch, "--pitch"), lambda = metres(wavelength, "--wavelength");
  if (!(p > 0)) throwUsage("--pitch: must be a positive length");
  if (!(lambda > 0)) throwUsage("--wavelength: must be a positive length");
  std::vector<double> depths;
  const bool stack = !py::isinstance<py::str>(depth) && py::isinstance<py::sequence>(depth);
  if (stack)
    for (const py::handle d : depth.cast<py::sequence>()) depths.push_back(metres(d, "--depth"));
  else
    depths.push_back(metres(depth, "--depth"));
  if (depths.empty()) throwUsage("--depth: give at least one");
  for (double d : depths)
    if (!(d > 0)) throwUsage("--depth: must be a positive length");
  cgh::Pupil pu;
  pu.radius = pupil.is_none() ? 0.0 : metres(pupil, "--pupil");
  if (pu.radius < 0) throwUsage("--pupil: must not be negative");
  if (!eye.is_none()) {
    py::sequence e = eye.cast<py::sequence>();
    if (py::len(e) != 2) throwUsage("--eye: expected (x, y)");
    pu.x = metres(e[0], "--eye");
    pu.y = metres(e[1], "--eye");
  }
  if (propagation != "auto" && propagation != "vulkan" && propagation != "cpu")
    throwUsage("--propagation: " + propagation + " not in {auto,vulkan,cpu}");
  const py::dtype out = dtype.is_none() ? py::dtype::of<float>() : py::dtype::from_args(dtype);
  const bool single = out.equal(py::dtype::of<float>());
  if (!single && !out.equal(py::dtype::of<double>())) throwUsage("dtype: float32 or float64");
  const std::string deviceName = device.is_none() ? std::string() : std::string(py::str(device));
  const cgh::ComplexField f = complexField(field, p, lambda);
  const size_t n = size_t(f.width) * size_t(f.height);
  std::vector<double> all(n * depths.size());
  {
    py::gil_scoped_release nogil;
    bool vulkan = propagation == "vulkan" ||
                  (propagation == "auto" && cli::resolveBackend(cli::Backend::Auto, deviceName) == cli::Backend::Vulkan);
    std::unique_ptr<gpu::VulkanContext> ctx;
    std::unique_ptr<gpu::PropagationPass> pass;
    cgh::Propagator propagate = [](const cgh::ComplexField& g, double z) { return cgh::propagate(g, z); };
    if (vulkan) {
      ctx = std::make_unique<gpu::VulkanContext>(deviceName, cli::validationRequested());
      // Without double on the device (VkFFT's transforms are double) the CPU's KISS FFT does
      // it, as in the CLI.
      if (ctx->info().float64) {
        pass = std::make_unique<gpu::PropagationPass>(*ctx, f.width, f.height);
        propagate = [&](const cgh::ComplexField& g, double z) { return pass->propagate(g, z); };
      }
    }
    for (size_t k = 0; k < depths.size(); ++k) {
      const std::vector<double> one = cgh::reconstructIntensity(f, depths[k], pu, propagate);
      // The CLI's mean over one hologram: one[k] / 1.
      std::copy(one.begin(), one.end(), all.begin() + std::ptrdiff_t(k * n));
    }
    if (ctx) {
      pass.reset();
      cli::throwOnValidationMessages(*ctx);
    }
  }
  std::vector<py::ssize_t> shape = {f.height, f.width};
  if (stack) shape.insert(shape.begin(), py::ssize_t(depths.size()));
  if (!single) return ownedArray(std::move(all), shape);
  std::vector<float> narrow(all.begin(), all.end());
  return ownedArray(std::move(narrow), shape);
}

py::array_t<uint8_t> toneMap(const py::array& intensity, const py::object& white, double percentile) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(intensity);
  if (!a || a.ndim() < 2) throwUsage("intensity: expected an (H, W) or (N, H, W) array");
  if (!(percentile >= 1.0 && percentile <= 100.0)) throwUsage("--percentile: " + std::to_string(percentile) + " not in [1 - 100]");
  const size_t images = a.ndim() == 3 ? size_t(a.shape(0)) : 1;
  const size_t n = size_t(a.size()) / std::max<size_t>(images, 1);
  std::vector<std::vector<double>> all(images);
  for (size_t k = 0; k < images; ++k) all[k].assign(a.data() + k * n, a.data() + (k + 1) * n);
  const double w = white.is_none() ? cgh::whiteLevel(all, percentile) : white.cast<double>();
  std::vector<uint8_t> out;
  out.reserve(size_t(a.size()));
  for (const auto& image : all) {
    const std::vector<uint8_t> one = cgh::toneMap(image, w);
    out.insert(out.end(), one.begin(), one.end());
  }
  std::vector<py::ssize_t> shape(a.shape(), a.shape() + a.ndim());
  return ownedArray(std::move(out), shape);
}

py::array_t<uint8_t> encode(const py::array& field, const py::object& slm, const py::object& lut,
                            const py::object& correction, const py::object& correction2pi,
                            const py::object& blaze, const py::object& lens,
                            const py::object& packing, const py::object& pitch,
                            const py::object& wavelength) {
  auto a = py::array_t<std::complex<float>, py::array::c_style | py::array::forcecast>::ensure(field);
  if (!a || a.ndim() != 2) throwUsage("field: expected a 2-D complex array (H, W)");
  const int height = int(a.shape(0)), width = int(a.shape(1));
  const std::span<const std::complex<float>> values(a.data(), size_t(a.size()));
  const bool plain = slm.is_none() && lut.is_none() && correction.is_none() && blaze.is_none() &&
                     lens.is_none() && packing.is_none();
  if (plain) {  // spec §7's kinoform: the CLI's PREFIX.png
    std::vector<uint8_t> levels(values.size());
    {
      py::gil_scoped_release nogil;
      cgh::encodeKinoform(values, levels);
    }
    return ownedArray(std::move(levels), {height, width});
  }
  OptionArgs args;
  args.text("--size", std::to_string(width) + "x" + std::to_string(height));
  args.length("--pitch", pitch);
  args.length("--wavelength", wavelength);
  if (!slm.is_none()) args.text("--slm", std::string(py::str(slm)));
  if (!lut.is_none()) args.text("--lut", std::string(py::str(lut)));
  if (!correction.is_none()) args.text("--correction", std::string(py::str(correction)));
  args.real("--correction-2pi", correction2pi);
  if (!blaze.is_none()) {
    if (py::isinstance<py::str>(blaze)) {
      args.text("--blaze", blaze.cast<std::string>());
    } else {  // cycles per pixel: fx, or (fx, fy)
      std::string text;
      const py::sequence b = py::isinstance<py::sequence>(blaze) ? blaze.cast<py::sequence>()
                                                                 : py::make_tuple(blaze).cast<py::sequence>();
      for (const py::handle f : b) {
        char buffer[64];
        std::snprintf(buffer, sizeof buffer, "%.17g", f.cast<double>());
        text += (text.empty() ? "" : ",") + std::string(buffer);
      }
      args.text("--blaze", text);
    }
  }
  args.length("--lens", lens);
  if (!packing.is_none()) args.text("--packing", packing.cast<std::string>());
  cli::RenderOptions o;
  parseHologramOptions(args, o, true);
  const cli::RenderRequest q = cli::makeRequest(o, "");
  const cgh::SlmEncoding& e = *q.encoding;
  std::vector<uint8_t> frame;
  {
    py::gil_scoped_release nogil;
    frame = cgh::encodeFrame(e, values);
  }
  const int channels = e.packing.channels();
  if (channels == 1) return ownedArray(std::move(frame), {e.frameHeight(), e.frameWidth()});
  return ownedArray(std::move(frame), {e.frameHeight(), e.frameWidth(), channels});
}

py::list devices() {
  std::vector<gpu::DeviceInfo> list;
  {
    py::gil_scoped_release nogil;
    list = gpu::listDevices();
  }
  py::list out;
  for (const gpu::DeviceInfo& d : list) {
    py::dict j;
    j["index"] = d.index;
    j["name"] = d.name;
    j["type"] = d.type;
    j["api_version"] = std::to_string(VK_VERSION_MAJOR(d.apiVersion)) + "." +
                       std::to_string(VK_VERSION_MINOR(d.apiVersion)) + "." +
                       std::to_string(VK_VERSION_PATCH(d.apiVersion));
    j["driver_version"] = d.driver;
    j["max_storage_buffer_range_bytes"] = d.maxStorageBufferRange;
    j["max_compute_workgroup_count"] =
        py::make_tuple(d.maxComputeWorkGroupCount[0], d.maxComputeWorkGroupCount[1], d.maxComputeWorkGroupCount[2]);
    j["max_compute_workgroup_invocations"] = d.maxComputeWorkGroupInvocations;
    j["device_local_bytes"] = d.deviceLocalBytes;
    j["shader_float64"] = d.shaderFloat64;
    j["fp64"] = d.float64;
    j["hologram_precision"] = d.float64 ? "fp64" : "float-float";
    j["usable"] = d.hasComputeQueue;
    out.append(j);
  }
  return out;
}

py::list slmProfiles() {
  py::list out;
  for (const std::string& name : cgh::listSlmProfiles()) {
    const cgh::SlmProfile p = cgh::loadSlmProfile(name);
    py::dict j;
    j["name"] = p.name;
    j["vendor"] = p.vendor;
    j["model"] = p.model;
    j["resolution_px"] = py::make_tuple(p.width, p.height);
    j["pitch_m"] = p.pitchMetres;
    j["phase_levels"] = p.phaseLevels;
    j["packing"] = cgh::packingName(p.packing);
    j["refresh_hz"] = p.refreshHz;
    j["wavelength_m"] = py::make_tuple(p.wavelengthMinMetres, p.wavelengthMaxMetres);
    out.append(j);
  }
  return out;
}

}  // namespace

}  // namespace holocast::python

PYBIND11_MODULE(_holocast, m) {
  using namespace holocast;
  using namespace holocast::python;
  namespace py = pybind11;
  // The docstrings carry their own signature line, as the CLI's --help does.
  py::options options;
  options.disable_function_signatures();
  m.doc() = doc::kModule;
  m.attr("__version__") = cli::version();

  // spec §10's kinds: a bad option or input is the caller's (ValueError), the rest RuntimeError;
  // the message is the CLI's line without "holocast: error: ".
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      const bool caller = e.kind() == ErrorKind::Usage || e.kind() == ErrorKind::Input;
      PyErr_SetString(caller ? PyExc_ValueError : PyExc_RuntimeError, oneLine(e.what()).c_str());
    }
  });

  py::class_<Scene, std::shared_ptr<Scene>>(m, "Scene", doc::kScene)
      .def_static("load", &loadScene, py::arg("path"), py::arg("fit") = py::none(),
                  py::arg("camera") = py::none(), doc::kSceneLoad)
      .def_property_readonly("path", [](const Scene& s) { return s.path; })
      .def_property_readonly("fit", [](const Scene& s) -> py::object {
        if (s.fit.empty()) return py::none();
        return py::float_(cgh::parseLength(s.fit, "--fit"));
      }, "--fit in metres, or None")
      .def_property_readonly("camera", [](const Scene& s) -> py::object {
        if (s.camera.empty()) return py::none();
        return py::str(s.camera);
      }, "--camera, or None (the scene's only camera, or none)")
      .def_property_readonly("time", [](const Scene& s) { return s.time; }, "The pose's time in seconds (pose())")
      .def_property_readonly("animation", [](const Scene& s) -> py::object {
        if (s.animation.empty()) return py::none();
        return py::str(s.animation);
      }, "The --animation text of the pose, or None (the default selection)")
      .def_property_readonly("loop", [](const Scene& s) { return s.loop; })
      .def_property_readonly("warnings", [](const Scene& s) { return s.scene->warnings; },
                             "What the importer could not support, one line each")
      .def_property_readonly("nodes", &sceneNodes, doc::kSceneNodes)
      .def_property_readonly("animations", &sceneAnimations, doc::kSceneAnimations)
      .def("bounds", &sceneBounds, py::arg("pitch") = py::none(), py::arg("wavelength") = py::none(),
           doc::kSceneBounds)
      .def("pose", [](py::object self, double t, const py::object& animation, bool loop) {
        Scene& s = self.cast<Scene&>();
        const std::string text = animationText(animation);
        anim::selectAnimations(*s.scene, anim::AnimationSelection::parse(text));  // its checks
        OptionArgs args;
        args.duration("--time", py::float_(t));
        cli::RenderOptions o;
        parseHologramOptions(args, o, false);
        cli::makeRequest(o, s.path);  // --time's checks
        s.time = t;
        s.animation = text;
        s.loop = loop;
        return self;
      }, py::arg("t"), py::arg("animation") = py::none(), py::arg("loop") = false, doc::kScenePose)
      .def("set_node_offset", [](Scene& s, const py::handle& node, const py::handle& offset) {
        const size_t k = nodeIndex(s, node);
        const glm::dmat4 m = offsetMatrix(offset);
        for (int c = 0; c < 4; ++c)
          for (int r = 0; r < 4; ++r)
            if (!std::isfinite(m[c][r])) throwUsage("node " + std::to_string(k) + ": the offset transform is not finite");
        std::lock_guard lock(s.offsets->mutex);
        if (s.offsets->offsets.empty()) s.offsets->offsets.assign(s.scene->nodes.size(), glm::dmat4(1.0));
        s.offsets->offsets[k] = m;
        ++s.offsets->version;
      }, py::arg("node"), py::arg("offset"), doc::kSetNodeOffset)
      .def("node_offset", [](const Scene& s, const py::handle& node) {
        const size_t k = nodeIndex(s, node);
        std::lock_guard lock(s.offsets->mutex);
        return matrixArray(k < s.offsets->offsets.size() ? s.offsets->offsets[k] : glm::dmat4(1.0));
      }, py::arg("node"), "The node's offset (4x4, identity when none)")
      .def("clear_node_offsets", [](Scene& s) {
        std::lock_guard lock(s.offsets->mutex);
        s.offsets->offsets.clear();
        ++s.offsets->version;
      }, "Takes every node offset away")
      .def("__repr__", [](const Scene& s) {
        return "holocast.Scene('" + s.path + "', fit=" + (s.fit.empty() ? "None" : "'" + s.fit + "'") +
               ", time=" + std::to_string(s.time) + ", nodes=" + std::to_string(s.scene->nodes.size()) + ")";
      });

  m.def("render", &render, py::arg("scene"), py::arg("size") = py::none(), py::arg("pitch") = py::none(),
        py::arg("wavelength") = 635e-9, py::arg("theta_step") = 0.01 * std::numbers::pi / 180.0,
        py::arg("quality") = "interactive", py::arg("stride") = py::none(), py::arg("offset") = py::make_tuple(0, 0),
        py::arg("seed") = 1, py::arg("phase_field") = "lattice", py::arg("backend") = "auto",
        py::arg("device") = py::none(), py::kw_only(), py::arg("slm") = py::none(),
        py::arg("source") = "auto", py::arg("phase_cell") = "auto", py::arg("ka") = 0.2, py::arg("kd") = 0.8,
        py::arg("kernel") = "auto", py::arg("force") = false, py::arg("progress") = false,
        py::arg("full_output") = false, doc::kRender);
  m.def("reconstruct", &reconstruct, py::arg("field"), py::arg("depth"), py::arg("pitch"),
        py::arg("wavelength"), py::arg("pupil") = py::none(), py::arg("eye") = py::make_tuple(0.0, 0.0),
        py::kw_only(), py::arg("propagation") = "auto", py::arg("device") = py::none(),
        py::arg("dtype") = py::none(), doc::kReconstruct);
  m.def("tone_map", &toneMap, py::arg("intensity"), py::arg("white") = py::none(),
        py::arg("percentile") = 99.5, doc::kToneMap);
  m.def("encode", &encode, py::arg("field"), py::arg("slm") = py::none(), py::arg("lut") = py::none(),
        py::arg("correction") = py::none(), py::arg("correction_2pi") = py::none(),
        py::arg("blaze") = py::none(), py::arg("lens") = py::none(), py::arg("packing") = py::none(),
        py::kw_only(), py::arg("pitch") = py::none(), py::arg("wavelength") = py::none(), doc::kEncode);
  m.def("devices", &devices, doc::kDevices);
  m.def("slm_profiles", &slmProfiles, doc::kSlmProfiles);
  m.def("shipped_scene", &cli::shippedScene, py::arg("file"), doc::kShippedScene);
  addStream(m);
}
