// The bench's reports of a run: the markdown tables (printed, and
// results.md), results.csv (one row per configuration), results.json (every
// measurement) and the plot bench/plot.py draws from the JSON.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "bench/measure.h"

namespace shafts {

// The device's name and driver, as the reports name it.
std::string device_description(const Device& d);

// The markdown report up to the goals (goals.h adds them).
std::string markdown_report(const BenchRun& run);
std::string csv_report(const BenchRun& run);
// The JSON report without its "goals" (goals.h makes them).
nlohmann::json json_report(const BenchRun& run);

// results.{md,csv,json} in out_dir, and the plot where python3 has matplotlib.
void write_reports(const std::string& out_dir, const std::string& md, const std::string& csv,
                   const nlohmann::json& json);

}  // namespace shafts
