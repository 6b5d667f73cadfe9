// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// The fitting benchmark on real models (CGAL's test data, as Debian's
/// libcgal-demo ships it): each model sampled at several sizes and noise
/// levels, fitted by Surfel and reconstructed by CGAL's Poisson and advancing
/// front on the same points in the same run, each result measured against
/// the source mesh.

#include <QString>
#include <vector>

namespace surfel::bench {

struct ModelBenchOptions {
    QString archive = "/usr/share/doc/libcgal-dev/data.tar.gz";
    bool quick = false;     ///< 2,000 points, clean and 1% noise
    std::vector<int> sizes;        ///< points per sample; empty: 500, 2,000 and 10,000 (quick: 2,000)
    std::vector<double> noises;    ///< of the diagonal; empty: 0, 0.5% and 1% (quick: 0 and 1%)
    bool peers = true;      ///< CGAL's reconstructions beside Surfel's
    bool paper = true;      ///< the paper's method (model::fitPaper) beside Surfel's
    bool load = false;      ///< Surfel also on one thread, and both beside a process keeping a core busy
    /// Steps Surfel's fitted surface then runs free, as in the editor, to see
    /// whether it keeps its topology and stays one set of particles; 0: none.
    int relaxSteps = 0;
    QString csv, chart;     ///< where the rows and the chart go
};

/// Runs the benchmark and prints a line a run and a summary table; false
/// (with the reason on stderr) when the data is not installed.
bool runModelBenchmark(const ModelBenchOptions& options);

}  // namespace surfel::bench
