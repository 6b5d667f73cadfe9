// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// The Solver dock: the residual (largest force on a free particle) and the
/// kinetic energy over the last steps, on a log scale, with the solver's
/// rate, the step in use and its stability margin (the estimated largest
/// stable step over the step taken: below 1 the run is past the limit).

#include "model/snapshot.h"

#include <QWidget>
#include <deque>
#include <functional>

class QLabel;
class QLineSeries;
class QLogValueAxis;
class QValueAxis;

namespace surfel::app {

class SolverPanel : public QWidget {
    Q_OBJECT
public:
    using Source = std::function<model::SnapshotPtr()>;
    explicit SolverPanel(Source source, QWidget* parent = nullptr);

    /// Reads the newest snapshot and extends the plot (the window's timer calls it).
    void sample();
    /// Forgets the history (a new document).
    void clear();

    // read by tests
    int samples() const { return int(m_history.size()); }
    QString marginText() const;
    QString rateText() const;

private:
    struct Sample {
        std::uint64_t step;
        double residual, kinetic;
    };
    void redraw();

    Source m_source;
    std::deque<Sample> m_history;
    std::uint64_t m_lastRevision = 0;
    qint64 m_lastMs = 0;
    std::uint64_t m_lastStep = 0;
    QLabel *m_rate, *m_step, *m_margin, *m_awake;
    QLineSeries *m_residual, *m_kinetic;
    QValueAxis* m_x;
    QLogValueAxis* m_y;
};

}  // namespace surfel::app
