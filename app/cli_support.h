// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// What the headless commands share: their errors and exit codes, argument
/// checks, scene loading and saving, progress on a terminal. Internal to the
/// command line (cli.cpp dispatches; cli_scene.cpp and cli_output.cpp hold
/// the commands).

#include "model/guarded_run.h"
#include "model/world.h"

#include <QCommandLineParser>
#include <QString>
#include <QStringList>
#include <QTextStream>
#include <chrono>
#include <cstdint>
#include <functional>

namespace surfel::app::cli {

constexpr int kBadInput = 2;
constexpr int kDiverged = 1;

/// Thrown for bad input; runCli turns it into one stderr line and exit 2.
struct UsageError {
    QString message;
};

/// Thrown when the simulation diverges beyond the guard: one line, exit 1.
struct Diverged {
    QString message;
};

QTextStream& out();

/// The one line a diverged run prints (relax and run write nothing then).
int diverged(const QString& scene, const model::RunReport& run);

/// The step the run took and its stability margin, in the scene's time unit.
QString stepLine(const model::World& w, const model::RunReport& run);

/// `:default` and `:weld`, `:cut`, ... name the scenes embedded in the executable.
QString scenePath(const QString& arg);
model::World load(const QString& arg);
void save(const model::World& w, const QString& path);

/// The output named by option `name`, checked before any work is done: its
/// folder exists and is writable, and nothing is there that may not be
/// replaced (a folder, a device, a FIFO, a read-only file).
QString checkedOutput(const QCommandLineParser& p, const QString& name);
/// The -o the command must have ("missing -o WHAT; usage" without it), checked as above.
QString requiredOutput(const QCommandLineParser& p, const QString& what, const QString& usage);

/// "relax: 1200 of 20000 steps (6%)" on stderr, redrawn twice a second, when
/// stderr is a terminal and the command's output is not machine-read.
class Progress {
public:
    Progress(QString what, bool quiet);
    ~Progress() { finish(); }
    /// Clears the line: the command's own report follows.
    void finish();
    void show(const QString& text);
    void steps(long long done, long long total);
    std::function<void(long long)> stepper(long long total) {
        return [this, total](long long done) { steps(done, total); };
    }

private:
    QString m_what;
    bool m_on;
    bool m_drawn = false;
    std::chrono::steady_clock::time_point m_last;
};

/// Parses the command's arguments; --help prints the usage and exits.
QStringList parse(QCommandLineParser& p, const QStringList& args, const QString& usage, int positional);
double positiveNumber(const QCommandLineParser& p, const QString& name, double fallback);
int positiveInt(const QCommandLineParser& p, const QString& name, int fallback, int maxValue);
/// The figure scenes' names joined by `sep`.
QString figureList(const QString& sep);
/// --threads, where given, becomes the scene's solver thread count.
void applyThreads(model::World& w, const QCommandLineParser& p);

/// Relaxes for --steps before an export or a render; a run that diverges
/// is bad input to them (nothing is written).
void relaxFor(model::World& w, const QCommandLineParser& p, const QString& name);

/// Peak resident memory of this process so far, in MiB.
double peakMemoryMiB();

int cmdNew(const QStringList& args);
int cmdRun(const QStringList& args);
int cmdRelax(const QStringList& args);
int cmdInfo(const QStringList& args);
int cmdExport(const QStringList& args);
int cmdFit(const QStringList& args);
int cmdRender(const QStringList& args);

}  // namespace surfel::app::cli
