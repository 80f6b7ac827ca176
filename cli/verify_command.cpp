// `seedlab verify`: runs the engine verification cases (dem::verify, engine/src/verification.cpp)
// and prints one row per checked quantity: case, quantity, expected value and its source,
// obtained value, relative error, tolerance and pass/fail. Exit 0 when every case passes.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "dem/verification.hpp"
#include "store/atomic_file.hpp"

namespace dem::cli {

namespace {

struct VerifyOptions {
  std::string filter, json;
  bool list = false, quick = false;
};

std::string num(double v) { return fmt::format("{:.4g}", v); }

/// Prints rows as columns padded to their widest cell, the first row being the header.
void printTable(const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::size_t> width;
  for (const auto& r : rows) {
    width.resize(std::max(width.size(), r.size()), 0);
    for (std::size_t c = 0; c < r.size(); ++c) width[c] = std::max(width[c], r[c].size());
  }
  for (std::size_t i = 0; i < rows.size(); ++i) {
    std::string line;
    for (std::size_t c = 0; c < rows[i].size(); ++c) {
      line += c + 1 < rows[i].size() ? fmt::format("{:<{}}  ", rows[i][c], width[c]) : rows[i][c];
    }
    std::printf("%s\n", line.c_str());
    if (i == 0) {
      std::size_t total = 0;
      for (std::size_t w : width) total += w + 2;
      std::printf("%s\n", std::string(total - 2, '-').c_str());
    }
  }
}

int verifyList(const VerifyOptions& o) {
  std::vector<std::vector<std::string>> rows = {{"case", "set-up"}};
  for (const auto& c : verify::listCases()) {
    if (!verify::matchesFilter(c.name, o.filter)) continue;
    rows.push_back({c.name, c.description + (c.slow ? " [slow: skipped by --quick]" : "")});
  }
  printTable(rows);
  return cExitOk;
}

nlohmann::json toJson(const std::vector<verify::CaseResult>& results, std::size_t casesPassed, std::size_t cases, double seconds) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& r : results) {
    rows.push_back({{"case", r.name},         {"quantity", r.quantity}, {"expected", r.expected},
                    {"source", r.source},     {"obtained", r.obtained}, {"rel_error", r.relError},
                    {"tolerance", r.tolerance}, {"pass", r.pass},       {"unit", r.unit},
                    {"detail", r.detail},     {"case_seconds", r.seconds}});
  }
  return {{"cases", cases}, {"cases_passed", casesPassed}, {"passed", casesPassed == cases}, {"seconds", seconds}, {"results", rows}};
}

int verifyRun(const VerifyOptions& o) {
  if (o.list) return verifyList(o);
  verify::RunOptions opt;
  opt.filter = o.filter;
  opt.quick = o.quick;
  const bool tty = ::isatty(::fileno(stderr)) != 0;
  const auto t0 = std::chrono::steady_clock::now();
  auto progress = [&](const verify::CaseInfo& c, std::size_t i, std::size_t n) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, tty ? "\r\033[Kverify: [%zu/%zu] %s (%.1f s)" : "verify: [%zu/%zu] %s (%.1f s)\n", i + 1, n, c.name.c_str(), t);
    std::fflush(stderr);
  };
  const std::vector<verify::CaseResult> results = verify::runCases(opt, progress);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (tty) std::fprintf(stderr, "\r\033[K");
  if (results.empty()) {
    std::fprintf(stderr, "seedlab: error: --filter '%s': no verification case matches; 'seedlab verify --list' names them\n",
                 o.filter.c_str());
    return cExitUsage;
  }

  std::vector<std::vector<std::string>> rows = {
      {"case", "quantity", "expected", "unit", "source", "obtained", "rel. error", "tol.", "result"}};
  std::vector<std::string> caseOrder;
  std::vector<bool> casePass;
  std::size_t quantitiesPassed = 0;
  for (const auto& r : results) {
    if (caseOrder.empty() || caseOrder.back() != r.name) {
      caseOrder.push_back(r.name);
      casePass.push_back(true);
    }
    casePass.back() = casePass.back() && r.pass;
    quantitiesPassed += r.pass ? 1 : 0;
    rows.push_back({r.name, r.quantity, num(r.expected), r.unit, r.source, num(r.obtained), fmt::format("{:.2e}", r.relError),
                    num(r.tolerance), r.pass ? "pass" : "FAIL"});
  }
  printTable(rows);
  bool firstNote = true;
  for (const auto& r : results) {
    if (r.pass) continue;
    if (firstNote) std::printf("\nfailed:\n");
    firstNote = false;
    std::printf("  %s: %s: expected %s %s (%s), obtained %s%s%s\n", r.name.c_str(), r.quantity.c_str(), num(r.expected).c_str(),
                r.unit.c_str(), r.source.c_str(), num(r.obtained).c_str(), r.detail.empty() ? "" : "; ", r.detail.c_str());
  }
  const auto casesPassed = static_cast<std::size_t>(std::count(casePass.begin(), casePass.end(), true));
  std::printf("\nverify: %zu of %zu cases passed (%zu of %zu quantities, %.1f s)\n", casesPassed, caseOrder.size(), quantitiesPassed,
              results.size(), seconds);
  if (!o.json.empty()) {
    if (auto w = store::writeFileAtomic(o.json, toJson(results, casesPassed, caseOrder.size(), seconds).dump(2) + "\n"); !w) {
      std::fprintf(stderr, "seedlab: error: --json: %s\n", w.error().c_str());
      return cExitFailed;
    }
  }
  return casesPassed == caseOrder.size() ? cExitOk : cExitFailed;
}

}  // namespace

void registerVerifyCommand(CLI::App& app) {
  auto o = std::make_shared<VerifyOptions>();
  auto* v = app.add_subcommand("verify", "Run the engine verification cases and print expected against obtained");
  v->add_option("--filter", o->filter, "only cases whose name contains this (comma-separated: any of them)");
  v->add_flag("--list", o->list, "list the cases and their set-ups, run nothing");
  v->add_flag("--quick", o->quick, "skip the slow cases (bisections)");
  v->add_option("--json", o->json, "also write the results to this JSON file (atomically)");
  v->callback([o] { setExitCode(verifyRun(*o)); });
}

}  // namespace dem::cli
