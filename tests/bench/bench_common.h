// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// What the benchmarks share: their flags and rendering a chart offscreen.

#include <QChart>
#include <QChartView>
#include <QStringList>
#include <csignal>
#include <sched.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace surfel::bench {

/// A CPU-bound process pinned to core 0 for as long as this object lives.
class BusyCore {
public:
    BusyCore() {
        m_pid = fork();
        if (m_pid == 0) {
            prctl(PR_SET_PDEATHSIG, SIGKILL);   // never outlive a benchmark that crashed
            cpu_set_t one;
            CPU_ZERO(&one);
            CPU_SET(0, &one);
            sched_setaffinity(0, sizeof one, &one);
            volatile unsigned long spin = 0;
            for (;;) spin = spin + 1;
        }
    }
    ~BusyCore() {
        if (m_pid <= 0) return;
        kill(m_pid, SIGKILL);
        waitpid(m_pid, nullptr, 0);
    }
    BusyCore(const BusyCore&) = delete;
    BusyCore& operator=(const BusyCore&) = delete;

private:
    pid_t m_pid;
};

/// Charts render offscreen unless the caller chose a platform: a benchmark
/// must run on a machine without a display. Call before QApplication.
inline void offscreenByDefault() {
    if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
}

/// `--quick`, `--csv FILE` and `--chart FILE.png`, with the given defaults.
struct BenchArgs {
    bool quick = false;
    QString csv, chart;
    BenchArgs(const QStringList& args, const QString& csvDefault, const QString& chartDefault) {
        quick = args.contains("--quick");
        const auto value = [&](const QString& flag, const QString& fallback) {
            const int i = args.indexOf(flag);
            return i >= 0 && i + 1 < args.size() ? args[i + 1] : fallback;
        };
        csv = value("--csv", csvDefault);
        chart = value("--chart", chartDefault);
    }
};

/// Legend below, antialiased, grabbed to a PNG (Qt Charts draws offscreen).
inline void saveChart(QChart* chart, const QString& path, int width, int height) {
    chart->legend()->setAlignment(Qt::AlignBottom);
    QChartView view(chart);   // takes the chart
    view.setRenderHint(QPainter::Antialiasing);
    view.resize(width, height);
    view.grab().save(path);
}

}  // namespace surfel::bench
