// The figure of `amm sweep` (docs/SWEEPS.md): each layout's final detected landmarks and
// final localization accuracy, with their 95 % bootstrap intervals over replicates,
// against the swept value, one line per method.
//
// Promise: point i's position on the x axis is its value when every point sets the same
// keys (KEY=VALUE overrides) to one number, the same within a point, and the points'
// numbers increase; its tick label is then that number and the axis is named by the
// overrides' keys (joined by " = "). When those numbers are positive, more than two, and
// two neighbours are closer than 5 % of their span (10, 50, 200, 1000), the positions are
// their base-10 logarithms instead and the name ends in " (log scale)". Otherwise the
// points stand at 0, 1, ...: when every point sets the same keys, labelled by their
// values (", " between) on an axis named by the keys; else labelled "point K" on an axis
// named "sweep point". Columns are the layouts and series the methods in the order they
// first appear in the points' results; a (layout, method) a point did not run has no
// value there. With one replicate there are no bars.
#pragma once

#include <string>
#include <vector>

#include "experiment/experiment.h"
#include "render/sweep_figure.h"

namespace amm {

SweepFigureInput sweep_figure_input(const std::vector<std::vector<std::string>>& overrides,
                                    const std::vector<ExperimentResult>& results);
// The title (the sweep's name, its points and replicates), the x axis name, a caption
// (what the bars are) and columns wide enough for the axis name.
SweepFigureDef sweep_figure_def(const std::string& name, const std::vector<std::vector<std::string>>& overrides,
                                const std::vector<ExperimentResult>& results);
// sweep.png and sweep.svg in `dir`; returns the paths written.
std::vector<std::string> write_sweep_figures(const std::string& dir, const std::string& name,
                                             const std::vector<std::vector<std::string>>& overrides,
                                             const std::vector<ExperimentResult>& results);

}  // namespace amm
