// holocast: the command line. spec §10: exit 0 on success, 2 on a usage error, 1 otherwise,
// with one line `holocast: error: ...` on stderr; 128 + the signal after SIGINT or SIGTERM.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "holocast/runtime/cli/check_numerics.h"
#include "holocast/runtime/cli/commands.h"
#include "holocast/runtime/cli/interrupt.h"
#include "holocast/runtime/cli/reconstruct_command.h"
#include "holocast/runtime/cli/report_command.h"
#include "holocast/runtime/cli/scene_command.h"
#include "holocast/runtime/cli/stream_command.h"
#include "holocast/runtime/cli/usb_command.h"
#include "holocast/cgh/error.h"

int main(int argc, char** argv) {
  using namespace holocast;
  cli::installSignalHandlers();
  CLI::App app{
      "holocast: full-parallax ray-casting holograms with occlusion (Zhang, Tan, Jin 2013), "
      "computed with Vulkan.\nUnits take SI suffixes: 635nm, 8um, 125mm, 0.01deg, 1.5mrad."};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("holocast ") + cli::version());
  cli::RenderOptions render;
  cli::BenchOptions bench;
  cli::InfoOptions info;
  CLI::App* renderCmd = cli::addRenderCommand(app, render);
  CLI::App* infoCmd = cli::addInfoCommand(app, info);
  CLI::App* benchCmd = cli::addBenchCommand(app, bench);
  cli::CheckNumericsOptions numerics;
  CLI::App* numericsCmd = cli::addCheckNumericsCommand(app, numerics);
  cli::SceneOptions sceneOptions;
  CLI::App* sceneCmd = cli::addSceneCommand(app, sceneOptions);
  cli::ReconstructOptions reconstruct;
  CLI::App* reconstructCmd = cli::addReconstructCommand(app, reconstruct);
  cli::ReportOptions report;
  CLI::App* reportCmd = cli::addReportCommand(app, report);
  cli::StreamOptions stream;
  CLI::App* streamCmd = cli::addStreamCommand(app, stream);
  cli::RecordOptions record;
  CLI::App* recordCmd = cli::addRecordCommand(app, record);
  cli::ReplayOptions replay;
  CLI::App* replayCmd = cli::addReplayCommand(app, replay);
  cli::UsbOptions usb;
  CLI::App* usbCmd = cli::addUsbCommand(app, usb);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string what = e.what();
    for (auto& c : what)
      if (c == '\n') c = ' ';
    std::fprintf(stderr, "holocast: error: %s (see holocast --help)\n", what.c_str());
    return 2;
  }
  try {
    if (*renderCmd) return cli::runRenderCommand(render);
    if (*infoCmd) return cli::runInfoCommand(info);
    if (*benchCmd) return cli::runBenchCommand(bench);
    if (*numericsCmd) return cli::runCheckNumericsCommand(numerics);
    if (*sceneCmd) return cli::runSceneCommand(sceneOptions);
    if (*reconstructCmd) return cli::runReconstructCommand(reconstruct);
    if (*reportCmd) return cli::runReportCommand(report);
    if (*streamCmd) return cli::runStreamCommand(stream);
    if (*recordCmd) return cli::runRecordCommand(record);
    if (*replayCmd) return cli::runReplayCommand(replay);
    if (*usbCmd) return cli::runUsbCommand(usb);
  } catch (const Error& e) {
    std::string what = e.what();
    for (auto& c : what)
      if (c == '\n') c = ' ';
    std::fprintf(stderr, "holocast: error: %s\n", what.c_str());
    return e.exitStatus();
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "holocast: error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "holocast: error: %s\n", e.what());
    return 1;
  }
  return 2;
}
