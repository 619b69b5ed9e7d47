// pomona: the command-line front end. Exit codes: 0 done, 1 a failure of the machine (a full disk,
// no EGL display) or an internal error, 2 bad input.

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <stdexcept>

#include "tools/commands.h"

int main(int argc, char** argv) {
  // Logs and warnings go to stderr so stdout stays the command's own output.
  spdlog::set_default_logger(spdlog::stderr_color_mt("pomona"));
  spdlog::set_pattern("%^%l%$: %v");
  CLI::App app{"Pomona: a physics-based orchard harvesting simulator"};
  app.require_subcommand(1);
  int code = 0;
  pomona::AddRunCommand(app, code);
  pomona::AddMergeCommand(app, code);
  pomona::AddCompareCommand(app, code);
  pomona::AddReportCommand(app, code);
  pomona::AddValidateCommand(app, code);
  pomona::AddOrchardCommand(app, code);
  pomona::AddRenderCommand(app, code);
  pomona::AddDatasetCommand(app, code);
  pomona::AddPickCommand(app, code);
  pomona::AddPlanBenchCommand(app, code);
  pomona::AddTrainCommand(app, code);
  pomona::AddEvalCommand(app, code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "pomona: error: %s\n", e.what());
    return 2;
  } catch (const std::runtime_error& e) {  // the machine failed it: a full disk, no EGL display
    std::fprintf(stderr, "pomona: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pomona: internal error: %s\n", e.what());
    return 1;
  }
  return code;
}
