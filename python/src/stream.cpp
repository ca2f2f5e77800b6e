// The frame loop runs to its end once started, so it runs on a thread of its own. Each frame's
// onFrame (on that thread) copies the levels into a one-frame queue; __next__ takes from it
// without the GIL; the loop poses frame k only once Python has handled frame k-2, so it is paced
// by the Python loop that consumes it and a node moved there shows two frames later. The loop's thread never touches Python: node offsets reach it through the
// Scene's NodeOffsets (a mutex), applied by the control callback before each frame is posed.
#include "stream.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "holocast/anim/animated_scene.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/units.h"
#include "holocast/device/sink.h"
#include "holocast/gpu/vulkan_context.h"
#include "holocast/runtime/cli/render_job.h"
#include "holocast/runtime/engine/frame_loop.h"
#include "arrays.h"
#include "docstrings.h"
#include "options.h"
#include "scene.h"

namespace holocast::python {

namespace {

using namespace std::chrono_literals;

struct FrameItem {
  engine::FrameInfo info;
  std::vector<uint8_t> levels;
};

// Keyword arguments of Stream: the hologram and SLM options by their CLI names.
void streamOption(OptionArgs& args, const std::string& key, const py::handle& v) {
  auto text = [&](const char* option) {
    if (!v.is_none()) args.text(option, std::string(py::str(v)));
  };
  if (key == "size") args.pair("--size", v, 'x');
  else if (key == "pitch") args.length("--pitch", v);
  else if (key == "wavelength") args.length("--wavelength", v);
  else if (key == "theta_step") args.angle("--theta-step", v);
  else if (key == "quality") text("--quality");
  else if (key == "stride") args.integer("--stride", v);
  else if (key == "seed") args.integer("--seed", v);
  else if (key == "phase_field") text("--phase-field");
  else if (key == "phase_cell") {
    if (py::isinstance<py::str>(v)) text("--phase-cell");
    else args.length("--phase-cell", v);
  } else if (key == "source") text("--source");
  else if (key == "ka") args.real("--ka", v);
  else if (key == "kd") args.real("--kd", v);
  else if (key == "backend") text("--backend");
  else if (key == "device") text("--device");
  else if (key == "kernel") text("--kernel");
  else if (key == "slm") text("--slm");
  else if (key == "lut") text("--lut");
  else if (key == "correction") text("--correction");
  else if (key == "correction_2pi") args.real("--correction-2pi", v);
  else if (key == "blaze") {
    if (v.is_none() || py::isinstance<py::str>(v)) return text("--blaze");
    std::string t;
    const py::sequence b = py::isinstance<py::sequence>(v) ? v.cast<py::sequence>() : py::make_tuple(v).cast<py::sequence>();
    for (const py::handle f : b) {
      char buffer[64];
      std::snprintf(buffer, sizeof buffer, "%.17g", f.cast<double>());
      t += (t.empty() ? "" : ",") + std::string(buffer);
    }
    args.text("--blaze", t);
  } else if (key == "lens") args.length("--lens", v);
  else if (key == "packing") text("--packing");
  else if (key == "planes") text("--planes");
  else throw py::type_error("Stream() got an unexpected keyword argument '" + key + "'");
}

double seconds(const py::handle& v, const char* option) {
  if (py::isinstance<py::str>(v)) return cgh::parseDuration(v.cast<std::string>(), option);
  if (py::isinstance<py::bool_>(v) || !(py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v)))
    throwUsage(std::string(option) + ": expected a duration in seconds (a float, or a text with its unit)");
  return v.cast<double>();
}

double positive(const py::handle& v, const char* option, double lo, double hi) {
  if (py::isinstance<py::bool_>(v) || !(py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v)))
    throwUsage(std::string(option) + ": expected a number");
  const double x = v.cast<double>();
  if (!(x >= lo && x <= hi)) {  // CLI11's Range message
    char buffer[160];
    std::snprintf(buffer, sizeof buffer, "%s: Value %g not in range %g to %g", option, x, lo, hi);
    throwUsage(buffer);
  }
  return x;
}

class Stream {
 public:
  Stream(std::shared_ptr<Scene> scene, const std::vector<std::string>& sinkSpecs, const py::kwargs& kwargs)
      : scene_(std::move(scene)) {
    OptionArgs args;
    scene_->addOptions(args);
    double duration = 0, hold = 0;
    bool allowPrimary = false;
    for (const auto& [k, v] : kwargs) {
      const std::string key = py::str(k);
      if (key == "allow_primary") {
        allowPrimary = v.cast<bool>();
      } else if (key == "frames") {
        if (!v.is_none()) frames_ = uint64_t(positive(v, "--frames", 1, 1e8));
      } else if (key == "fps") {
        if (!v.is_none()) st_.fps = positive(v, "--fps", 0.001, 10000.0);
      } else if (key == "duration") {
        if (!v.is_none()) duration = seconds(v, "--duration");
      } else if (key == "target_fps") {
        if (!v.is_none()) st_.targetFps = positive(v, "--target-fps", 0.001, 10000.0);
      } else if (key == "max_stride") {
        if (!v.is_none()) st_.maxStride = int(positive(v, "--max-stride", 1, 100000));
      } else if (key == "hold") {
        if (!v.is_none()) hold = seconds(v, "--hold");
      } else {
        streamOption(args, key, v);
      }
    }
    cli::RenderOptions o;
    parseHologramOptions(args, o, true);
    cli::RenderRequest q = cli::makeRequest(o, scene_->path);
    cli::resolveStreamBackend(q, "streaming");
    backend_ = cli::backendName(q.backend);
    st_.hologram = q.settings;
    st_.t0 = q.timeSeconds;
    st_.frames = frames_;
    st_.duration = duration;
    st_.hold = hold;
    st_.encoding = q.encoding;
    st_.cyclePlanes = q.cyclePlanes;
    const cgh::Fan fan = cgh::makeFan(st_.hologram);
    anim::AnimatedSceneOptions sceneOptions;
    sceneOptions.selection = q.animation;
    sceneOptions.placement = q.placement;
    sceneOptions.placement.fitHalfAngle = fan.thetaMax;
    animated_ = std::make_unique<anim::AnimatedScene>(*scene_->scene, sceneOptions);
    if (st_.encoding) {
      frameWidth_ = st_.encoding->frameWidth();
      frameHeight_ = st_.encoding->frameHeight();
      channels_ = st_.encoding->packing.channels();
    } else {
      frameWidth_ = st_.hologram.width;
      frameHeight_ = st_.hologram.height;
    }
    const int patternBits = q.encoding ? q.encoding->packing.patternBits() : 8;
    for (const std::string& spec : sinkSpecs) {
      device::SinkOptions sinkOptions;
      sinkOptions.allowPrimary = allowPrimary;
      sinkOptions.validation = cli::validationRequested();
      sinkOptions.patternBits = patternBits;
      owned_.push_back(device::makeSink(spec, sinkOptions));
      sinks_.push_back(owned_.back().get());
    }
    if (q.backend == cli::Backend::Vulkan) {
      py::gil_scoped_release nogil;
      ctx_.emplace(q.device, cli::validationRequested());
      st_.kernel = cli::resolveKernel(q.kernel, *ctx_, animated_->geometry().triangleCount());
    }
  }

  ~Stream() { stop(); }

  void start() {
    if (started_) return;
    started_ = true;
    thread_ = std::thread([this] { loop(); });
  }

  // Stops the loop and waits for its thread (the caller holds the GIL or not: the thread
  // never needs it).
  void stop() {
    stopFlag_ = true;
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    changed_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

  py::object next() {
    start();
    {
      // The Python loop's body for every frame yielded so far has run: the frame after next
      // may be posed (control below).
      std::lock_guard lock(mutex_);
      consumed_ = yielded_;
    }
    changed_.notify_all();
    for (;;) {
      std::optional<FrameItem> item;
      bool done = false;
      {
        py::gil_scoped_release nogil;
        std::unique_lock lock(mutex_);
        changed_.wait_for(lock, 50ms, [&] { return !queue_.empty() || done_; });
        if (!queue_.empty()) {
          item = std::move(queue_.front());
          queue_.pop_front();
          ++yielded_;
        }
        done = done_ && queue_.empty() && !item;
      }
      changed_.notify_all();
      if (item) return frame(std::move(*item));
      if (done) {
        {
          py::gil_scoped_release nogil;
          stop();
        }
        if (error_ && !errorRaised_) {
          errorRaised_ = true;
          std::rethrow_exception(error_);
        }
        throw py::stop_iteration();
      }
      if (PyErr_CheckSignals() != 0) {
        py::gil_scoped_release nogil;
        stop();
        py::gil_scoped_acquire gil;
        throw py::error_already_set();
      }
    }
  }

  // raise: rethrow an error of the loop not yet raised (not while another exception unwinds).
  void close(bool raise) {
    {
      py::gil_scoped_release nogil;
      stop();
    }
    if (raise && error_ && !errorRaised_) {
      errorRaised_ = true;
      std::rethrow_exception(error_);
    }
  }

  py::dict summary() const {
    std::lock_guard lock(mutex_);
    py::dict d;
    d["frames"] = summary_.frames;
    d["computed"] = summary_.computed;
    d["device"] = summary_.device;
    d["kernel"] = summary_.kernel;
    d["backend"] = backend_;
    d["width"] = summary_.width;
    d["height"] = summary_.height;
    d["seconds"] = summary_.seconds;
    d["late"] = summary_.late;
    d["dropped"] = summary_.dropped;
    d["stride_changes"] = summary_.strideChanges;
    d["interrupted"] = summary_.interrupted;
    d["stop_reason"] = summary_.stopReason;
    d["finished"] = done_;
    return d;
  }

  const std::string& backend() const { return backend_; }

 private:
  void loop() {
    engine::StreamSummary summary;
    std::exception_ptr error;
    auto onFrame = [this](const engine::FrameInfo& info, std::span<const uint8_t> levels) {
      FrameItem item{info, std::vector<uint8_t>(levels.begin(), levels.end())};
      std::unique_lock lock(mutex_);
      changed_.wait(lock, [&] { return queue_.size() < capacity_ || stop_; });
      if (stop_) return;
      queue_.push_back(std::move(item));
      lock.unlock();
      changed_.notify_all();
    };
    // Before frame k is posed (while frame k-1 is computed): wait until the Python loop has
    // handled frame k-2, then take the Scene's offsets if they changed. So what the loop's
    // body does with frame n shows from frame n+2 on, whatever the timing.
    auto control = [this](anim::AnimatedScene& s, uint64_t k, double) {
      {
        std::unique_lock lock(mutex_);
        changed_.wait(lock, [&] { return consumed_ + 1 >= k || stop_; });
        if (stop_) return false;
      }
      std::vector<glm::dmat4> offsets;
      {
        std::lock_guard lock(scene_->offsets->mutex);
        if (scene_->offsets->version == appliedVersion_) return true;
        appliedVersion_ = scene_->offsets->version;
        offsets = scene_->offsets->offsets;
      }
      for (size_t k = 0; k < s.scene().nodes.size(); ++k)
        s.setNodeOffset(k, k < offsets.size() ? offsets[k] : glm::dmat4(1.0));
      return true;
    };
    try {
      summary = ctx_ ? engine::runFrameLoop(*animated_, *ctx_, st_, sinks_, onFrame, control, {}, &stopFlag_)
                     : engine::runFrameLoop(*animated_, st_, sinks_, onFrame, control, {}, &stopFlag_);
      if (ctx_) cli::throwOnValidationMessages(*ctx_);
      // A sink that went away ends the stream with an error, as in `holocast stream`.
      if (!summary.stopReason.empty() && !summary.interrupted)
        throw Error(ErrorKind::Device, summary.stopReason);
    } catch (...) {
      error = std::current_exception();
    }
    {
      std::lock_guard lock(mutex_);
      summary_ = std::move(summary);
      error_ = error;
      done_ = true;
    }
    changed_.notify_all();
  }

  py::tuple frame(FrameItem&& item) {
    const engine::FrameInfo& f = item.info;
    py::dict info;
    info["index"] = f.index;
    info["time_s"] = f.time;
    info["stride"] = f.stride;
    info["offset"] = py::make_tuple(f.offsetA, f.offsetB);
    info["accumulated"] = f.accumulated;
    info["computed"] = f.computed;
    info["late"] = f.late;
    info["xxh3"] = engine::hashHex(f.hash);
    py::dict times;
    times["animate"] = f.times.animate;
    times["upload"] = f.times.upload;
    times["hologram"] = f.times.hologram;
    times["encode"] = f.times.encode;
    times["sinks"] = f.times.sinks;
    times["frame"] = f.times.frame;
    info["times_s"] = times;
    std::vector<py::ssize_t> shape = {frameHeight_, frameWidth_};
    if (channels_ > 1) shape.push_back(channels_);
    py::array_t<uint8_t> levels = ownedArray(std::move(item.levels), shape);
    levels.attr("setflags")(py::arg("write") = false);
    return py::make_tuple(info, levels);
  }

  std::shared_ptr<Scene> scene_;
  std::unique_ptr<anim::AnimatedScene> animated_;
  std::optional<gpu::VulkanContext> ctx_;
  engine::StreamSettings st_;
  std::vector<std::unique_ptr<device::FrameSink>> owned_;
  std::vector<device::FrameSink*> sinks_;
  std::string backend_;
  uint64_t frames_ = 0;
  int frameWidth_ = 0, frameHeight_ = 0, channels_ = 1;
  size_t capacity_ = 1;  // frames handed over and not yet taken
  uint64_t appliedVersion_ = 0;  // the scene's offsets are applied at frame 0 when any was set

  std::thread thread_;
  bool started_ = false;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<FrameItem> queue_;
  bool stop_ = false;  // under mutex_
  uint64_t yielded_ = 0, consumed_ = 0;  // frames given to Python; of them, those it handled
  bool done_ = false;
  std::exception_ptr error_;
  bool errorRaised_ = false;
  engine::StreamSummary summary_;
  std::atomic<bool> stopFlag_{false};  // the loop's stop (checked once a frame); set by stop()
};

}  // namespace

void addStream(py::module_& m) {
  py::class_<Stream>(m, "Stream", doc::kStream)
      .def(py::init([](std::shared_ptr<Scene> scene, const std::vector<std::string>& sinks, const py::kwargs& kwargs) {
             return std::make_unique<Stream>(std::move(scene), sinks, kwargs);
           }),
           py::arg("scene"), py::arg("sinks") = std::vector<std::string>{})
      .def("__enter__", [](py::object self) {
        self.cast<Stream&>().start();
        return self;
      })
      .def("__exit__", [](Stream& s, const py::object& type, const py::object&, const py::object&) {
        s.close(type.is_none());
        return false;
      })
      .def("__iter__", [](py::object self) { return self; })
      .def("__next__", &Stream::next)
      .def("close", [](Stream& s) {
        s.close(true);
      }, "Stops the stream (the sinks are closed: a files sink writes its manifest) and waits for it")
      .def_property_readonly("summary", &Stream::summary,
                             "The stream's summary so far: frames, computed, device, kernel, backend, ...")
      .def_property_readonly("backend", &Stream::backend, "vulkan or fast-cpu (auto resolved)");
}

}  // namespace holocast::python
