#include "app/stats/statistics.h"

#include <boost/math/distributions/beta.hpp>
#include <boost/math/distributions/normal.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <ostream>
#include <random>
#include <set>

#include "app/stats/svg_plot.h"
#include "base/check.h"

namespace sortie::app {

namespace {

struct AxisDefinition {
  const char* axis;
  const char* unit;
  double TrackingMetrics::*field;
};

constexpr AxisDefinition kAxes[] = {
    {"x", "m", &TrackingMetrics::mae_x},     {"y", "m", &TrackingMetrics::mae_y},
    {"z", "m", &TrackingMetrics::mae_z},     {"yaw", "rad", &TrackingMetrics::mae_yaw},
    {"vx", "m/s", &TrackingMetrics::mae_vx}, {"vy", "m/s", &TrackingMetrics::mae_vy},
    {"vz", "m/s", &TrackingMetrics::mae_vz},
};

double Mean(const std::vector<double>& values) {
  if (values.empty()) return 0.0;
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

// Linear interpolation between order statistics (the "type 7" quantile of R and NumPy).
double Quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  const double position = q * static_cast<double>(sorted.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, sorted.size() - 1);
  const double fraction = position - static_cast<double>(below);
  return sorted[below] + (sorted[above] - sorted[below]) * fraction;
}

std::string Format(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

std::string CampaignLabel(const CampaignRecord& c) {
  std::string label = "campaign " + std::to_string(c.id);
  if (!c.controller.empty()) label += " (" + c.controller + ")";
  return label;
}

// ---- table -------------------------------------------------------------------------------------

struct TableRow {
  std::string label;
  std::vector<std::string> cells;
};

void PrintTable(std::ostream& out, const std::vector<std::string>& header,
                const std::vector<TableRow>& rows) {
  std::vector<std::size_t> widths(header.size(), 0);
  for (std::size_t i = 0; i < header.size(); ++i) widths[i] = header[i].size();
  for (const TableRow& row : rows) {
    widths[0] = std::max(widths[0], row.label.size());
    for (std::size_t i = 0; i < row.cells.size() && i + 1 < widths.size(); ++i) {
      widths[i + 1] = std::max(widths[i + 1], row.cells[i].size());
    }
  }
  const auto print_line = [&](const std::string& first, const std::vector<std::string>& cells) {
    std::string line = "  " + first + std::string(widths[0] - first.size(), ' ');
    for (std::size_t i = 0; i < cells.size() && i + 1 < widths.size(); ++i) {
      line += "   " + cells[i] + std::string(widths[i + 1] - cells[i].size(), ' ');
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out << line << "\n";
  };
  print_line(header[0], std::vector<std::string>(header.begin() + 1, header.end()));
  for (const TableRow& row : rows) print_line(row.label, row.cells);
}

std::string Ratio(int numerator, int denominator, const std::optional<double>& rate) {
  std::string text = std::to_string(numerator) + "/" + std::to_string(denominator);
  if (rate) text += " (" + Format("%.1f", *rate * 100.0) + "%)";
  return text;
}

const AxisError* FindAxis(const std::vector<AxisError>& errors, std::string_view axis) {
  for (const AxisError& e : errors) {
    if (e.axis == axis) return &e;
  }
  return nullptr;
}
const AxisError* FindAxis(const CampaignStatistics& s, std::string_view axis) {
  return FindAxis(s.errors, axis);
}

}  // namespace

std::string MpcSolvesLine(const CampaignStatistics& s) {
  const TrackerUsage& u = s.tracker_usage;
  if (u.mpc_solves == 0) return "";
  std::string line = "MPC solves: " + std::to_string(u.mpc_solves) +
                     ", converged within the tick: " + std::to_string(u.mpc_converged_solves) +
                     " (" + Format("%.1f", 100.0 * s.mpc_converged_fraction.value_or(0.0)) +
                     " %), failed: " + std::to_string(u.mpc_failed_solves);
  if (s.tracker_usage_trials < s.counts.trials) {
    line += " (" + std::to_string(s.tracker_usage_trials) + " of " +
            std::to_string(s.counts.trials) + " trials recorded them)";
  }
  return line;
}

namespace {

void WriteTable(std::ostream& out, const std::vector<CampaignStatistics>& campaigns) {
  for (const CampaignStatistics& s : campaigns) {
    const CampaignRecord& c = s.campaign;
    out << "Campaign " << c.id << ": " << c.mission_name << " on " << c.world;
    if (!c.controller.empty()) out << ", controller " << c.controller;
    if (!c.engine.empty()) out << ", engine " << c.engine;
    out << "\n  " << s.counts.trials << "/" << c.trial_count << " trials, seeds " << c.seed_first
        << ".." << c.seed_last << ", faults "
        << (c.fault_scenario_path.empty() ? std::string("none") : c.fault_scenario_path)
        << ", created " << c.created << ", sortie " << c.sortie_version << "\n";
    if (s.tracker_usage_trials > 0) {  // schema 3 (issue 16)
      const TrackerUsage& u = s.tracker_usage;
      out << "  trackers flew: acceleration " << u.acceleration_periods << " periods, mpc "
          << u.mpc_periods << " periods\n";
      if (const std::string line = MpcSolvesLine(s); !line.empty()) out << "  " << line << "\n";
    }
  }
  out << "\n";

  std::vector<std::string> header = {"Table 6.3"};
  for (const CampaignStatistics& s : campaigns) header.push_back(CampaignLabel(s.campaign));
  std::vector<TableRow> rows;
  const auto add = [&](std::string label, auto cell) {
    TableRow row{std::move(label), {}};
    for (const CampaignStatistics& s : campaigns) row.cells.push_back(cell(s));
    rows.push_back(std::move(row));
  };
  add("Pick success rate", [](const CampaignStatistics& s) {
    return Ratio(s.counts.packages_picked, s.counts.packages_total, s.pick_success_rate);
  });
  const auto percent = [](const std::optional<ConfidenceInterval>& i) {
    return i ? "[" + Format("%.1f", i->low * 100.0) + ", " + Format("%.1f", i->high * 100.0) + "]%"
             : std::string("-");
  };
  add("  95% Wilson", [&](const CampaignStatistics& s) { return percent(s.pick_success_wilson); });
  add("  95% Clopper-Pearson",
      [&](const CampaignStatistics& s) { return percent(s.pick_success_clopper_pearson); });
  add("Overall success rate", [](const CampaignStatistics& s) {
    return Ratio(s.counts.successes, s.counts.trials, s.overall_success_rate);
  });
  add("  95% Wilson",
      [&](const CampaignStatistics& s) { return percent(s.overall_success_wilson); });
  add("  95% Clopper-Pearson",
      [&](const CampaignStatistics& s) { return percent(s.overall_success_clopper_pearson); });
  const auto seconds = [](const std::optional<SummaryStatistics>& t, double SummaryStatistics::*f) {
    return t ? Format("%.1f s", (*t).*f) : std::string("-");
  };
  add("Min pick time",
      [&](const CampaignStatistics& s) { return seconds(s.pick_time, &SummaryStatistics::min); });
  add("Mean pick time",
      [&](const CampaignStatistics& s) { return seconds(s.pick_time, &SummaryStatistics::mean); });
  add("Max pick time",
      [&](const CampaignStatistics& s) { return seconds(s.pick_time, &SummaryStatistics::max); });
  add("Mean total time",
      [&](const CampaignStatistics& s) { return seconds(s.total_time, &SummaryStatistics::mean); });
  add("Max total time",
      [&](const CampaignStatistics& s) { return seconds(s.total_time, &SummaryStatistics::max); });
  add("Packages placed in their slot", [](const CampaignStatistics& s) {
    return Ratio(s.placed_observed, s.placed_observed_total, s.placed_rate);
  });
  if (std::any_of(campaigns.begin(), campaigns.end(),
                  [](const CampaignStatistics& s) { return s.hardware_placed_unobserved > 0; })) {
    add("  hardware trials left out (unobserved)",
        [](const CampaignStatistics& s) { return std::to_string(s.hardware_placed_unobserved); });
  }
  // Table 6.3 reports the errors while picking; the whole flight's are Figure 6.10's.
  for (const bool picking : {true, false}) {
    for (const AxisDefinition& axis : kAxes) {
      const std::string name = axis.axis;
      const bool length = std::string_view(axis.unit) == "m";
      const bool speed = std::string_view(axis.unit) == "m/s";
      add(std::string("MAE ") + name + (picking ? " while picking" : " over the flight"),
          [&, picking](const CampaignStatistics& s) -> std::string {
            const AxisError* e = FindAxis(picking ? s.picking_errors : s.errors, name);
            if (e == nullptr) return "-";
            // The thesis reports lengths in cm and speeds in cm/s.
            const double scale = length || speed ? 100.0 : 1.0;
            const char* format = length || speed ? "%.2f" : "%.3f";
            const std::string unit = length ? "cm" : speed ? "cm/s" : axis.unit;
            return Format(format, e->mean * scale) + " " + unit + " [" +
                   Format(format, e->interval95.low * scale) + ", " +
                   Format(format, e->interval95.high * scale) + "]";
          });
    }
    add(std::string("RMS position error") + (picking ? " while picking" : " over the flight"),
        [picking](const CampaignStatistics& s) {
          const std::optional<double>& rms = picking ? s.picking_rms_position : s.rms_position;
          return rms ? Format("%.2f cm", *rms * 100.0) : std::string("-");
        });
  }
  PrintTable(out, header, rows);
  out << "  ([a, b]: bootstrap 95% interval over trials)\n\n";

  // Table 6.4: the union of modes, most frequent (summed over campaigns) first.
  std::map<std::string, int> totals;
  for (const CampaignStatistics& s : campaigns) {
    for (const FailureModeCount& f : s.failure_modes) totals[f.failure_mode] += f.failures;
  }
  std::vector<std::pair<std::string, int>> modes(totals.begin(), totals.end());
  std::stable_sort(modes.begin(), modes.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  std::vector<std::string> failure_header = {"Table 6.4 failure mode", "description"};
  for (const CampaignStatistics& s : campaigns) failure_header.push_back(CampaignLabel(s.campaign));
  std::vector<TableRow> failure_rows;
  for (const auto& [mode, total] : modes) {
    TableRow row{mode, {std::string(FailureModeDescription(mode))}};
    for (const CampaignStatistics& s : campaigns) {
      int count = 0;
      for (const FailureModeCount& f : s.failure_modes) {
        if (f.failure_mode == mode) count = f.failures;
      }
      row.cells.push_back(std::to_string(count));
    }
    failure_rows.push_back(std::move(row));
  }
  TableRow total_row{"total", {""}};
  for (const CampaignStatistics& s : campaigns) {
    total_row.cells.push_back(std::to_string(s.counts.trials - s.counts.successes));
  }
  failure_rows.push_back(std::move(total_row));
  PrintTable(out, failure_header, failure_rows);
  for (const CampaignStatistics& s : campaigns) {
    out << "\n" << CampaignLabel(s.campaign) << ": ";
    WriteConfusionTable(out, s.injected_vs_diagnosed);
  }
}

// ---- JSON --------------------------------------------------------------------------------------

std::string JsonOptional(const std::optional<double>& value) {
  return value ? JsonNumber(*value) : "null";
}

std::string JsonSummary(const std::optional<SummaryStatistics>& s) {
  if (!s) return "null";
  return "{\"count\": " + std::to_string(s->count) + ", \"min\": " + JsonNumber(s->min) +
         ", \"mean\": " + JsonNumber(s->mean) + ", \"max\": " + JsonNumber(s->max) + "}";
}

std::string JsonIntervals(const std::optional<ConfidenceInterval>& wilson,
                          const std::optional<ConfidenceInterval>& clopper_pearson) {
  if (!wilson || !clopper_pearson) return "null";
  return "{\"wilson\": [" + JsonNumber(wilson->low) + ", " + JsonNumber(wilson->high) +
         "], \"clopper_pearson\": [" + JsonNumber(clopper_pearson->low) + ", " +
         JsonNumber(clopper_pearson->high) + "]}";
}

void WriteJson(std::ostream& out, const std::vector<CampaignStatistics>& campaigns) {
  out << "{\"campaigns\": [";
  for (std::size_t i = 0; i < campaigns.size(); ++i) {
    const CampaignStatistics& s = campaigns[i];
    const CampaignRecord& c = s.campaign;
    out << (i > 0 ? ",\n" : "\n") << "  {\"id\": " << c.id
        << ", \"mission\": " << JsonString(c.mission_name) << ", \"world\": " << JsonString(c.world)
        << ", \"controller\": " << JsonString(c.controller)
        << ", \"engine\": " << JsonString(c.engine)
        << ", \"fault_scenario\": " << JsonString(c.fault_scenario_path)
        << ", \"seed_first\": " << c.seed_first << ", \"seed_last\": " << c.seed_last
        << ", \"trials_planned\": " << c.trial_count << ",\n   \"trials\": " << s.counts.trials
        << ", \"successes\": " << s.counts.successes
        << ", \"overall_success_rate\": " << JsonOptional(s.overall_success_rate)
        << ", \"overall_success_ci95\": "
        << JsonIntervals(s.overall_success_wilson, s.overall_success_clopper_pearson)
        << ", \"packages_total\": " << s.counts.packages_total
        << ", \"packages_picked\": " << s.counts.packages_picked
        << ", \"packages_placed\": " << s.placed_observed
        << ", \"packages_placed_of\": " << s.placed_observed_total
        << ", \"placed_rate\": " << JsonOptional(s.placed_rate)
        << ", \"hardware_trials_placed_unobserved\": " << s.hardware_placed_unobserved
        << ", \"pick_success_rate\": " << JsonOptional(s.pick_success_rate)
        << ", \"pick_success_ci95\": "
        << JsonIntervals(s.pick_success_wilson, s.pick_success_clopper_pearson)
        << ",\n   \"pick_time_s\": " << JsonSummary(s.pick_time)
        << ", \"total_time_s\": " << JsonSummary(s.total_time)
        << ",\n   \"tracked_trials\": " << s.tracked_trials << ", \"mean_absolute_error\": {";
    for (std::size_t a = 0; a < s.errors.size(); ++a) {
      const AxisError& e = s.errors[a];
      out << (a > 0 ? ", " : "") << JsonString(e.axis) << ": {\"mean\": " << JsonNumber(e.mean)
          << ", \"ci95\": [" << JsonNumber(e.interval95.low) << ", "
          << JsonNumber(e.interval95.high) << "], \"unit\": " << JsonString(e.unit) << "}";
    }
    out << "}, \"rms_position_m\": " << JsonOptional(s.rms_position)
        << ",\n   \"picking_tracked_trials\": " << s.picking_tracked_trials
        << ", \"picking_mean_absolute_error\": {";
    for (std::size_t a = 0; a < s.picking_errors.size(); ++a) {
      const AxisError& e = s.picking_errors[a];
      out << (a > 0 ? ", " : "") << JsonString(e.axis) << ": {\"mean\": " << JsonNumber(e.mean)
          << ", \"ci95\": [" << JsonNumber(e.interval95.low) << ", "
          << JsonNumber(e.interval95.high) << "], \"unit\": " << JsonString(e.unit) << "}";
    }
    const TrackerUsage& u = s.tracker_usage;
    out << "}, \"picking_rms_position_m\": " << JsonOptional(s.picking_rms_position)
        << ",\n   \"tracker_usage_trials\": " << s.tracker_usage_trials
        << ", \"acceleration_periods\": " << u.acceleration_periods
        << ", \"mpc_periods\": " << u.mpc_periods << ", \"mpc_solves\": " << u.mpc_solves
        << ", \"mpc_converged_solves\": " << u.mpc_converged_solves
        << ", \"mpc_failed_solves\": " << u.mpc_failed_solves
        << ", \"mpc_converged_fraction\": " << JsonOptional(s.mpc_converged_fraction)
        << ",\n   \"failure_modes\": [";
    for (std::size_t f = 0; f < s.failure_modes.size(); ++f) {
      const FailureModeCount& m = s.failure_modes[f];
      out << (f > 0 ? ", " : "") << "{\"mode\": " << JsonString(m.failure_mode)
          << ", \"description\": " << JsonString(FailureModeDescription(m.failure_mode))
          << ", \"failures\": " << m.failures << "}";
    }
    out << "],\n   \"injected_vs_diagnosed\": " << ConfusionJson(s.injected_vs_diagnosed) << "}";
  }
  out << "\n]}\n";
}

// ---- CSV ---------------------------------------------------------------------------------------

std::string CsvField(std::string_view text) {
  if (text.find_first_of(",\"\n") == std::string_view::npos) return std::string(text);
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

void WriteCsv(std::ostream& out, const std::vector<CampaignStatistics>& campaigns) {
  out << "metric,unit";
  for (const CampaignStatistics& s : campaigns) out << ",campaign_" << s.campaign.id;
  out << "\n";
  const auto row = [&](std::string_view metric, std::string_view unit, auto cell) {
    out << CsvField(metric) << "," << CsvField(unit);
    for (const CampaignStatistics& s : campaigns) out << "," << cell(s);
    out << "\n";
  };
  const auto optional = [](const std::optional<double>& v) {
    return v ? JsonNumber(*v) : std::string();
  };
  row("trials", "", [](const CampaignStatistics& s) { return std::to_string(s.counts.trials); });
  row("successes", "",
      [](const CampaignStatistics& s) { return std::to_string(s.counts.successes); });
  row("overall_success_rate", "",
      [&](const CampaignStatistics& s) { return optional(s.overall_success_rate); });
  const auto bound = [](const std::optional<ConfidenceInterval>& i, bool high) {
    return i ? JsonNumber(high ? i->high : i->low) : std::string();
  };
  for (const bool high : {false, true}) {
    row(std::string("overall_success_wilson95_") + (high ? "high" : "low"), "",
        [&](const CampaignStatistics& s) { return bound(s.overall_success_wilson, high); });
  }
  for (const bool high : {false, true}) {
    row(std::string("overall_success_clopper_pearson95_") + (high ? "high" : "low"), "",
        [&](const CampaignStatistics& s) {
          return bound(s.overall_success_clopper_pearson, high);
        });
  }
  row("packages_total", "",
      [](const CampaignStatistics& s) { return std::to_string(s.counts.packages_total); });
  row("packages_picked", "",
      [](const CampaignStatistics& s) { return std::to_string(s.counts.packages_picked); });
  row("pick_success_rate", "",
      [&](const CampaignStatistics& s) { return optional(s.pick_success_rate); });
  for (const bool high : {false, true}) {
    row(std::string("pick_success_wilson95_") + (high ? "high" : "low"), "",
        [&](const CampaignStatistics& s) { return bound(s.pick_success_wilson, high); });
  }
  for (const bool high : {false, true}) {
    row(std::string("pick_success_clopper_pearson95_") + (high ? "high" : "low"), "",
        [&](const CampaignStatistics& s) { return bound(s.pick_success_clopper_pearson, high); });
  }
  for (const auto& [name, field] :
       {std::pair{"min", &SummaryStatistics::min}, std::pair{"mean", &SummaryStatistics::mean},
        std::pair{"max", &SummaryStatistics::max}}) {
    row(std::string(name) + "_pick_time", "s", [&](const CampaignStatistics& s) {
      return s.pick_time ? JsonNumber((*s.pick_time).*field) : std::string();
    });
  }
  for (const auto& [name, field] :
       {std::pair{"min", &SummaryStatistics::min}, std::pair{"mean", &SummaryStatistics::mean},
        std::pair{"max", &SummaryStatistics::max}}) {
    row(std::string(name) + "_total_time", "s", [&](const CampaignStatistics& s) {
      return s.total_time ? JsonNumber((*s.total_time).*field) : std::string();
    });
  }
  for (const AxisDefinition& axis : kAxes) {
    const std::string name = axis.axis;
    for (const char* part : {"", "_ci95_low", "_ci95_high"}) {
      row("mae_" + name + part, axis.unit, [&](const CampaignStatistics& s) {
        const AxisError* e = FindAxis(s, name);
        if (e == nullptr) return std::string();
        const std::string_view p = part;
        return JsonNumber(p.empty()          ? e->mean
                          : p == "_ci95_low" ? e->interval95.low
                                             : e->interval95.high);
      });
    }
  }
  row("rms_position", "m", [&](const CampaignStatistics& s) { return optional(s.rms_position); });
  for (const AxisDefinition& axis : kAxes) {
    const std::string name = axis.axis;
    row("picking_mae_" + name, axis.unit, [&](const CampaignStatistics& s) {
      const AxisError* e = FindAxis(s.picking_errors, name);
      return e == nullptr ? std::string() : JsonNumber(e->mean);
    });
  }
  row("picking_rms_position", "m",
      [&](const CampaignStatistics& s) { return optional(s.picking_rms_position); });
  row("mpc_solves", "",
      [](const CampaignStatistics& s) { return std::to_string(s.tracker_usage.mpc_solves); });
  row("mpc_converged_solves", "", [](const CampaignStatistics& s) {
    return std::to_string(s.tracker_usage.mpc_converged_solves);
  });
  row("mpc_failed_solves", "", [](const CampaignStatistics& s) {
    return std::to_string(s.tracker_usage.mpc_failed_solves);
  });
  row("mpc_converged_fraction", "",
      [&](const CampaignStatistics& s) { return optional(s.mpc_converged_fraction); });
  std::set<std::string> modes;
  for (const CampaignStatistics& s : campaigns) {
    for (const FailureModeCount& f : s.failure_modes) modes.insert(f.failure_mode);
  }
  for (const std::string& mode : modes) {
    row("failures:" + mode, "", [&](const CampaignStatistics& s) {
      for (const FailureModeCount& f : s.failure_modes) {
        if (f.failure_mode == mode) return std::to_string(f.failures);
      }
      return std::string("0");
    });
  }
  // Injected vs diagnosed: "injected:<fault or none>:diagnosed:<mode or success>" trials.
  std::set<std::pair<std::string, std::string>> cells;
  for (const CampaignStatistics& s : campaigns) {
    for (const ConfusionRow& r : s.injected_vs_diagnosed.rows) {
      for (const auto& [mode, count] : r.diagnosed) cells.insert({r.fault, mode});
    }
  }
  for (const auto& [fault, mode] : cells) {
    row("injected:" + (fault.empty() ? std::string("none") : fault) + ":diagnosed:" + mode, "",
        [&](const CampaignStatistics& s) {
          for (const ConfusionRow& r : s.injected_vs_diagnosed.rows) {
            if (r.fault != fault) continue;
            const auto it = r.diagnosed.find(mode);
            return std::to_string(it == r.diagnosed.end() ? 0 : it->second);
          }
          return std::string("0");
        });
  }
}

}  // namespace

std::optional<SummaryStatistics> Summarise(const std::vector<double>& values) {
  if (values.empty()) return std::nullopt;
  const auto [min, max] = std::minmax_element(values.begin(), values.end());
  return SummaryStatistics{static_cast<int>(values.size()), *min, Mean(values), *max};
}

ConfidenceInterval BootstrapMeanInterval(const std::vector<double>& samples, int resamples,
                                         std::uint64_t seed, double level) {
  if (samples.empty()) return {};
  if (samples.size() == 1 || resamples < 1) {
    const double mean = Mean(samples);
    return {mean, mean};
  }
  std::mt19937_64 random(seed);
  const auto n = static_cast<std::uint64_t>(samples.size());
  std::vector<double> means(static_cast<std::size_t>(resamples));
  for (double& mean : means) {
    double sum = 0.0;
    for (std::uint64_t i = 0; i < n; ++i) {
      // Multiply-shift maps a 64-bit draw to [0, n): unlike std::uniform_int_distribution its
      // result is specified, so intervals match across standard libraries.
      const auto pick =
          static_cast<std::size_t>((static_cast<unsigned __int128>(random()) * n) >> 64);
      sum += samples[pick];
    }
    mean = sum / static_cast<double>(n);
  }
  std::sort(means.begin(), means.end());
  const double tail = (1.0 - level) / 2.0;
  return {Quantile(means, tail), Quantile(means, 1.0 - tail)};
}

CampaignStatistics ComputeStatistics(const TrialDatabase& database, std::int64_t campaign_id,
                                     const StatisticsOptions& options) {
  CampaignStatistics s;
  s.campaign = database.ReadCampaign(campaign_id);
  s.counts = database.Counts(campaign_id);
  // A database edited by hand (its schema is documented for queries) can hold more pick rows
  // than packages, or more successes than trials: refuse it rather than compute a rate above 1.
  if (s.counts.packages_picked > s.counts.packages_total || s.counts.successes > s.counts.trials) {
    throw TrialDatabaseError(TrialDatabaseError::Kind::kSqlite,
                             "campaign " + std::to_string(campaign_id) +
                                 " is inconsistent: " + std::to_string(s.counts.packages_picked) +
                                 " packages picked of " + std::to_string(s.counts.packages_total) +
                                 ", " + std::to_string(s.counts.successes) + " successes of " +
                                 std::to_string(s.counts.trials) + " trials");
  }
  if (s.counts.packages_total > 0) {
    s.pick_success_rate = static_cast<double>(s.counts.packages_picked) / s.counts.packages_total;
    s.pick_success_wilson = WilsonInterval(s.counts.packages_picked, s.counts.packages_total);
    s.pick_success_clopper_pearson =
        ClopperPearsonInterval(s.counts.packages_picked, s.counts.packages_total);
  }
  if (s.counts.trials > 0) {
    s.overall_success_rate = static_cast<double>(s.counts.successes) / s.counts.trials;
    s.overall_success_wilson = WilsonInterval(s.counts.successes, s.counts.trials);
    s.overall_success_clopper_pearson = ClopperPearsonInterval(s.counts.successes, s.counts.trials);
  }
  // Packages placed: the simulated world observed where they rest; hardware trials (no ground
  // truth of the packages, stored as 0 placed) are left out.
  s.placed_observed = s.counts.packages_placed;
  s.placed_observed_total = s.counts.packages_total;
  for (const int index : database.FinishedTrials(campaign_id)) {
    if (!database.ReadHardwareTrial(campaign_id, index)) continue;
    if (const std::optional<StoredTrial> trial = database.ReadTrial(campaign_id, index)) {
      ++s.hardware_placed_unobserved;
      s.placed_observed -= trial->result.packages_placed;
      s.placed_observed_total -= trial->result.packages_total;
    }
  }
  if (s.placed_observed_total > 0) {
    s.placed_rate = static_cast<double>(s.placed_observed) / s.placed_observed_total;
  }
  for (const PickRecord& pick : database.Picks(campaign_id)) {
    if (pick.pick_time) s.pick_times.push_back(*pick.pick_time);
    if (pick.place_time) s.total_times.push_back(*pick.place_time);
  }
  s.pick_time = Summarise(s.pick_times);
  s.total_time = Summarise(s.total_times);

  // Means over trials, each axis with its bootstrap interval (the same seeds for both phases).
  const auto summarise_errors = [&options](const std::vector<TrackingMetrics>& tracking,
                                           int* trials, std::vector<AxisError>* errors,
                                           std::optional<double>* rms_position) {
    *trials = static_cast<int>(tracking.size());
    if (tracking.empty()) return;
    std::uint64_t axis_seed = options.bootstrap_seed;
    for (const AxisDefinition& axis : kAxes) {
      std::vector<double> values;
      for (const TrackingMetrics& m : tracking) values.push_back(m.*axis.field);
      errors->push_back(
          AxisError{axis.axis, axis.unit, Mean(values),
                    BootstrapMeanInterval(values, options.bootstrap_resamples, axis_seed++)});
    }
    std::vector<double> rms;
    for (const TrackingMetrics& m : tracking) rms.push_back(m.rms_position);
    *rms_position = Mean(rms);
  };
  summarise_errors(database.Tracking(campaign_id), &s.tracked_trials, &s.errors, &s.rms_position);
  summarise_errors(database.Tracking(campaign_id, TrialDatabase::TrackingPhase::kPicking),
                   &s.picking_tracked_trials, &s.picking_errors, &s.picking_rms_position);
  const std::vector<TrackerUsage> usages = database.TrackerUsages(campaign_id);
  s.tracker_usage_trials = static_cast<int>(usages.size());
  for (const TrackerUsage& u : usages) {
    TrackerUsage& sum = s.tracker_usage;
    sum.acceleration_periods += u.acceleration_periods;
    sum.mpc_periods += u.mpc_periods;
    sum.mpc_solves += u.mpc_solves;
    sum.mpc_converged_solves += u.mpc_converged_solves;
    sum.mpc_failed_solves += u.mpc_failed_solves;
    sum.excluded_tracking_periods += u.excluded_tracking_periods;
  }
  if (s.tracker_usage.mpc_solves > 0) {
    s.mpc_converged_fraction = static_cast<double>(s.tracker_usage.mpc_converged_solves) /
                               static_cast<double>(s.tracker_usage.mpc_solves);
  }
  s.failure_modes = database.FailureModes(campaign_id);
  s.injected_vs_diagnosed = BuildConfusionMatrix(database.InjectedVsDiagnosedFaults(campaign_id));
  return s;
}

void WriteStatistics(std::ostream& out, const std::vector<CampaignStatistics>& campaigns,
                     StatisticsFormat format) {
  switch (format) {
    case StatisticsFormat::kTable:
      WriteTable(out, campaigns);
      return;
    case StatisticsFormat::kJson:
      WriteJson(out, campaigns);
      return;
    case StatisticsFormat::kCsv:
    case StatisticsFormat::kCsvMetrics:
      WriteCsv(out, campaigns);
      return;
  }
}

ConfidenceInterval WilsonInterval(int successes, int trials, double level) {
  SORTIE_CHECK(trials > 0 && successes >= 0 && successes <= trials, "a proportion k/n, 0<=k<=n");
  const double z =
      boost::math::quantile(boost::math::normal_distribution<double>(), 1.0 - (1.0 - level) / 2.0);
  const double n = trials, p = successes / n, z2 = z * z;
  const double centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
  const double half = z / (1.0 + z2 / n) * std::sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

ConfidenceInterval ClopperPearsonInterval(int successes, int trials, double level) {
  SORTIE_CHECK(trials > 0 && successes >= 0 && successes <= trials, "a proportion k/n, 0<=k<=n");
  const double alpha = 1.0 - level, k = successes, n = trials;
  const double low = successes == 0
                         ? 0.0
                         : boost::math::quantile(
                               boost::math::beta_distribution<double>(k, n - k + 1), alpha / 2.0);
  const double high =
      successes == trials
          ? 1.0
          : boost::math::quantile(boost::math::beta_distribution<double>(k + 1, n - k),
                                  1.0 - alpha / 2.0);
  return {low, high};
}

std::vector<std::string> StatisticsWarnings(const std::vector<CampaignStatistics>& campaigns) {
  std::vector<std::string> warnings;
  for (const CampaignStatistics& s : campaigns) {
    if (s.tracked_trials > 0 && s.tracked_trials < kFewTrialsForBootstrap) {
      warnings.push_back("campaign " + std::to_string(s.campaign.id) + ": the bootstrap " +
                         "intervals of the tracking errors rest on " +
                         std::to_string(s.tracked_trials) + " trial" +
                         (s.tracked_trials == 1 ? "" : "s") + "; take them as rough (" +
                         std::to_string(kFewTrialsForBootstrap) + " or more are needed)");
    }
  }
  for (std::size_t i = 1; i < campaigns.size(); ++i) {
    const CampaignRecord& a = campaigns[0].campaign;
    const CampaignRecord& b = campaigns[i].campaign;
    const auto differs = [&](const char* what, bool same, const std::string& x,
                             const std::string& y) {
      if (same) return;
      warnings.push_back("campaigns " + std::to_string(a.id) + " and " + std::to_string(b.id) +
                         " differ in their " + what + " ('" + x + "' and '" + y +
                         "'): the comparison is not of the controller or engine alone");
    };
    const auto file = [](const std::string& path, const std::string& hash) {
      return (path.empty() ? std::string("none") : path) +
             (hash.empty() ? "" : ", sha256 " + hash.substr(0, 12));
    };
    differs("mission", a.mission_hash == b.mission_hash, file(a.mission_path, a.mission_hash),
            file(b.mission_path, b.mission_hash));
    differs("world", a.world == b.world, a.world, b.world);
    differs("fault scenario", a.fault_scenario_hash == b.fault_scenario_hash,
            file(a.fault_scenario_path, a.fault_scenario_hash),
            file(b.fault_scenario_path, b.fault_scenario_hash));
  }
  return warnings;
}

void WriteTrialCsv(std::ostream& out, const TrialDatabase& database,
                   const std::vector<CampaignStatistics>& campaigns) {
  out << "campaign,trial,seed,outcome,failure_mode,packages_placed,packages_total,"
         "packages_picked,sim_time_s,wall_time_s,mae_x_m,mae_y_m,mae_z_m,mae_yaw_rad,mae_vx_m_s,"
         "mae_vy_m_s,mae_vz_m_s,rms_position_m\n";
  for (const CampaignStatistics& s : campaigns) {
    for (const int index : database.FinishedTrials(s.campaign.id)) {
      const std::optional<StoredTrial> stored = database.ReadTrial(s.campaign.id, index);
      if (!stored) continue;
      const TrialResult& r = stored->result;
      const int picked = static_cast<int>(std::count_if(
          r.picks.begin(), r.picks.end(), [](const PickRecord& p) { return p.pick_time; }));
      out << s.campaign.id << "," << index << "," << stored->seed << ","
          << (r.outcome == TrialOutcome::kSuccess ? "success" : "failure") << ","
          << CsvField(r.failure_mode)
          << ","
          // Empty for a hardware trial: where its packages rest was not observed.
          << (database.ReadHardwareTrial(s.campaign.id, index) ? std::string()
                                                               : std::to_string(r.packages_placed))
          << "," << r.packages_total << "," << picked << "," << JsonNumber(r.sim_time) << ","
          << JsonNumber(r.wall_time);
      if (r.tracking) {
        const TrackingMetrics& m = *r.tracking;
        for (const double v :
             {m.mae_x, m.mae_y, m.mae_z, m.mae_yaw, m.mae_vx, m.mae_vy, m.mae_vz, m.rms_position}) {
          out << "," << JsonNumber(v);
        }
      } else {
        out << ",,,,,,,,";
      }
      out << "\n";
    }
  }
}

std::string PickTimeHistogramSvg(const std::vector<CampaignStatistics>& campaigns) {
  HistogramPanel pick{"Pickup time", "time from start of pick to package held (s)", {}};
  HistogramPanel total{"Total time", "time from start of pick to package placed (s)", {}};
  for (const CampaignStatistics& s : campaigns) {
    pick.series.push_back({CampaignLabel(s.campaign), s.pick_times});
    total.series.push_back({CampaignLabel(s.campaign), s.total_times});
  }
  return HistogramFigureSvg("Pickup and total time for placing one box (Figure 6.11)",
                            {pick, total});
}

std::string TrackingErrorSvg(const std::vector<CampaignStatistics>& campaigns) {
  // One panel per unit (issue 21): position in m, yaw in rad, velocity in m/s.
  std::vector<ErrorBarPanel> panels;
  for (std::size_t a = 0; a < std::size(kAxes); ++a) {
    const std::string unit = kAxes[a].unit;
    if (panels.empty() || panels.back().y_label.find("(" + unit + ")") == std::string::npos) {
      panels.push_back({unit == "m"     ? "position"
                        : unit == "rad" ? "yaw"
                                        : "velocity",
                        "mean absolute error (" + unit + ")",
                        {},
                        {}});
      for (const CampaignStatistics& s : campaigns) {
        panels.back().series.push_back({CampaignLabel(s.campaign), {}, {}, {}});
      }
    }
    ErrorBarPanel& panel = panels.back();
    panel.categories.push_back(kAxes[a].axis);
    for (std::size_t c = 0; c < campaigns.size(); ++c) {
      if (a >= campaigns[c].errors.size()) continue;
      const AxisError& e = campaigns[c].errors[a];
      panel.series[c].values.push_back(e.mean);
      panel.series[c].lows.push_back(e.interval95.low);
      panel.series[c].highs.push_back(e.interval95.high);
    }
  }
  return ErrorBarFigureSvg("Mean absolute tracking error per axis (Figure 6.10)", panels);
}

}  // namespace sortie::app
