// Subcommands built on the later libraries: doe (calib/), and the ones wired as their
// libraries land (materials, verify, bench).
#include <cstdio>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "calib/design_table.hpp"
#include "calib/response_surface.hpp"
#include "cli/commands.hpp"

namespace dem::cli {

namespace {

struct DoeAnalyzeOptions {
  std::string file, model = "quadratic", response;
  std::vector<std::string> factors;
  double target = 0.0;
  bool hasTarget = false, minimise = false, sphere = false;
};

int doeAnalyze(const DoeAnalyzeOptions& o) {
  auto order = calib::parseModelOrder(o.model);
  if (!order) {
    std::fprintf(stderr, "seedlab: error: --model '%s': expected linear, 2fi or quadratic\n", o.model.c_str());
    return cExitUsage;
  }
  calib::AnalyzeOptions opt;
  opt.response = o.response;
  opt.model = *order;
  opt.factors = o.factors;
  if (o.hasTarget) opt.target = o.target;
  opt.minimise = o.minimise;
  opt.region = o.sphere ? calib::OptimisationRegion::Sphere : calib::OptimisationRegion::Cube;
  auto report = calib::analyzeDesignTable(o.file, opt);
  if (!report) {
    std::fprintf(stderr, "seedlab: error: %s\n", report.error().c_str());
    return cExitUsage;
  }
  std::fputs(report->c_str(), stdout);
  return cExitOk;
}

}  // namespace

void registerExtraCommands(CLI::App& app) {
  auto* doe = app.add_subcommand("doe", "Design of experiments: analyse a design table");
  doe->require_subcommand(1);
  auto da = std::make_shared<DoeAnalyzeOptions>();
  auto* analyze = doe->add_subcommand("analyze", "Fit a response surface to a CSV design table and print the ANOVA");
  analyze->add_option("file", da->file, "CSV file: a header row, factor columns and the response column")
      ->required()->check(CLI::ExistingFile);
  analyze->add_option("--model", da->model, "linear, 2fi or quadratic (default quadratic)");
  analyze->add_option("--response", da->response, "response column")->required();
  analyze->add_option("--factors", da->factors, "factor columns (default: all other columns but a run column)");
  auto* t = analyze->add_option("--target", da->target, "also report the optimum for this target value");
  analyze->add_flag("--minimise", da->minimise, "also report the minimum");
  analyze->add_flag("--sphere", da->sphere, "optimise within the design's sphere instead of the cube");
  analyze->callback([da, t] {
    da->hasTarget = t->count() > 0;
    setExitCode(doeAnalyze(*da));
  });
}

}  // namespace dem::cli
