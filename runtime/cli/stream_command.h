// The commands of the streaming engine, over engine::runFrameLoop
// (runtime/engine/frame_loop.h, which says how a frame is made and what overlaps):
//   holocast stream SCENE --sink SPEC [--sink SPEC...] [--frames N | --duration S] [--fps F]
//            [--target-fps F] [--hold S] [--control usb:dlpc900] [SLM encoding options]
//   holocast record SCENE --frames N --fps F --out DIR
//   holocast replay DIR [--check] [--device NAME]
//   holocast bench --stream (runStreamBench): the loop's stages and its overhead
//   holocast bench --soak (runSoakBench): resident memory and open files over a long stream
// Sinks: device/sink.h (files, null), device/display.h (display[:MONITOR]),
// device/dlpc900_sink.h (usb:dlpc900[:SERIAL]). The SLM encoding (--slm, --lut, --correction,
// --blaze, --lens, --packing) is built by makeRequest and applied on the device.
// Clocks: stream uses the wall clock unless --fps is given (then t = k / fps, as record and
// replay always do). Ctrl-C or SIGTERM stops after the frame in flight, closes the sinks, prints
// the summary and exits 130 or 143 (runtime/cli/interrupt.h; record then writes no record.json);
// a sink that goes away (window closed, monitor or controller unplugged, a files sink's disk
// full) ends the stream with its message and exit status 1.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "holocast/runtime/cli/commands.h"

namespace holocast::cli {

struct StreamOptions {
  std::string scene;
  std::vector<std::string> sinks;
  int frames = 0;
  std::string duration;  // a duration; 0 = until --frames or Ctrl-C
  double fps = 0;        // 0: wall clock
  std::string hold = "0s";
  double targetFps = 0;  // > 0: adapt the stride to hold this rate
  int maxStride = 0;     // the sparsest stride --target-fps may choose (0: the fan's n)
  bool allowPrimary = false;
  std::string control;          // --control usb:dlpc900[:SERIAL]
  std::string patternExposure;  // --pattern-exposure, a duration
  int usageEvery = 0;           // --usage-every N: what the process holds, every N frames
  RenderOptions render;
};

struct RecordOptions {
  std::string scene, out;
  int frames = 30;
  double fps = 30;
  RenderOptions render;
};

struct ReplayOptions {
  std::string dir;
  bool check = false;
  std::string device;  // default: the recorded device
};

CLI::App* addStreamCommand(CLI::App& app, StreamOptions& options);
CLI::App* addRecordCommand(CLI::App& app, RecordOptions& options);
CLI::App* addReplayCommand(CLI::App& app, ReplayOptions& options);
int runStreamCommand(const StreamOptions& options);
int runRecordCommand(const RecordOptions& options);
int runReplayCommand(const ReplayOptions& options);

}  // namespace holocast::cli
