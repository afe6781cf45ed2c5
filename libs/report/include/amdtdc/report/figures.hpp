#pragma once

#include <filesystem>
#include <string>

namespace amdtdc::report {

/// Figures are drawn by gnuplot (pngcairo) from the CSV files of an output folder. Each
/// function writes its gnuplot script next to the PNG (so a user can restyle it) and runs it.
/// Throws std::runtime_error naming the script when gnuplot is missing or fails.

/// DIR/timeseries.png (top-floor accel controlled vs uncontrolled, control force; as Figs. 6
/// and 7a–b) and DIR/psd.png (PSD of top-floor accel, as Fig. 7c), from DIR/timeseries.csv
/// and DIR/psd.csv.
void PlotSimulate(const std::filesystem::path& dir, const std::string& title);

/// DIR/fig5.png from DIR/sweep.csv: (a) normalised peak top-floor accel and (b) peak control
/// force against b̂/b, log x, as Fig. 5.
void PlotSweep(const std::filesystem::path& dir);

/// DIR/fig6.png: top-floor accel for three runs (sub-folders of DIR), as Fig. 6.
void PlotFig6(const std::filesystem::path& dir, const std::string runs[3],
              const std::string labels[3]);

/// DIR/fig7.png: accel, force and PSD of one run (a sub-folder of DIR), as Fig. 7.
void PlotFig7(const std::filesystem::path& dir, const std::string& run, const std::string& label);

/// Runs gnuplot on a script file in `dir`; throws with the script's name on failure.
void RunGnuplot(const std::filesystem::path& dir, const std::string& script_name,
                const std::string& script);

}  // namespace amdtdc::report
