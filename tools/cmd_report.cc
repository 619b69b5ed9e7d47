// pomona report: report.html of one or more run folders, side by side.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "common/atomic_file.h"
#include "episode/html_report.h"
#include "tools/commands.h"
#include "tools/scenario_args.h"

namespace pomona {
namespace fs = std::filesystem;

void AddReportCommand(CLI::App& app, int& code) {
  struct Options {
    std::vector<std::string> dirs;
    std::string out;
  };
  auto opts = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "report", "Write report.html: one self-contained page of one or more runs side by side (success with its "
                "interval, outcomes, success by distance, height and occlusion, errors, cycle and planning times, "
                "every episode with its replay command)");
  sub->add_option("dirs", opts->dirs, "run folders (pomona run --out)")->required()->check(CLI::ExistingDirectory);
  sub->add_option("--out", opts->out, "folder for report.html")->required();
  sub->callback([opts, &code] {
    PrepareOutputPath((fs::path(opts->out) / "report.html").string());
    const fs::path out = fs::absolute(opts->out);
    std::vector<HtmlRun> runs;
    for (const std::string& dir : opts->dirs) {
      HtmlRun r;
      r.folder = RunFolder::Read(dir);
      r.label = fs::path(dir).lexically_normal().filename().string();
      if (r.label.empty() || r.label == ".") r.label = fs::absolute(dir).lexically_normal().parent_path().filename().string();
      r.dir = fs::absolute(dir).lexically_normal().string();
      if (!r.folder.manifest.record.empty()) r.record_link = fs::relative(r.folder.manifest.record, out).string();
      runs.push_back(std::move(r));
    }
    const std::string path = (out / "report.html").string();
    WriteFileAtomic(path, HtmlReport(runs));
    std::printf("wrote %s (%zu run%s)\n", path.c_str(), runs.size(), runs.size() == 1 ? "" : "s");
    code = 0;
  });
}

}  // namespace pomona
