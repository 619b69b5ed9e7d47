#pragma once

#include <CLI/CLI.hpp>

namespace pomona {

// Each subcommand registers itself on the app; its callback stores the exit code in `code`.
void AddValidateCommand(CLI::App& app, int& code);
void AddOrchardCommand(CLI::App& app, int& code);
void AddRenderCommand(CLI::App& app, int& code);
void AddDatasetCommand(CLI::App& app, int& code);
void AddPickCommand(CLI::App& app, int& code);
void AddPlanBenchCommand(CLI::App& app, int& code);
void AddRunCommand(CLI::App& app, int& code);
void AddMergeCommand(CLI::App& app, int& code);
void AddCompareCommand(CLI::App& app, int& code);
void AddReportCommand(CLI::App& app, int& code);
void AddTrainCommand(CLI::App& app, int& code);
void AddEvalCommand(CLI::App& app, int& code);

}  // namespace pomona
