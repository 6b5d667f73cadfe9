// SPDX-License-Identifier: GPL-3.0-or-later
#include "cli_support.h"

#include "model/io/safe_file.h"
#include "model/io/scene_file.h"
#include "model/scenes/figures.h"

#include <cmath>
#include <cstdio>
#include <sys/resource.h>
#include <unistd.h>

namespace surfel::app::cli {

using namespace surfel::model;

QTextStream& out() {
    static QTextStream s(stdout);
    return s;
}

int diverged(const QString& scene, const RunReport& run) {
    std::fprintf(stderr, "surfel: %s: %s; nothing written\n", qPrintable(scene), run.error.c_str());
    return kDiverged;
}

QString stepLine(const World& w, const RunReport& run) {
    QString line = QString("dt %1 tau (scene %2").arg(run.dt, 0, 'g', 3).arg(w.params().dt, 0, 'g', 3);
    if (run.dt < w.params().dt) line += ", lowered to stay inside the stability limit";
    line += ")";
    if (run.margin > 0 && std::isfinite(run.margin)) line += QString(", stability margin %1x").arg(run.margin, 0, 'f', 1);
    if (run.rollbacks > 0) line += QString(", %1 rollbacks").arg(run.rollbacks);
    if (w.cappedSteps() > 0)
        line += QString(", particle creation capped in %1 steps (a step makes at most as many as the world holds)")
                    .arg(w.cappedSteps());
    return line;
}

QString scenePath(const QString& arg) {
    if (arg.startsWith(':') && !arg.startsWith(":/")) return ":/scenes/" + arg.mid(1) + ".surfel";
    return arg;
}

World load(const QString& arg) {
    try {
        return io::loadScene(scenePath(arg));
    } catch (const io::SceneError& e) {
        throw UsageError{QString::fromStdString(e.what())};
    }
}

void save(const World& w, const QString& path) {
    try {
        io::saveScene(w, path);
    } catch (const io::SceneError& e) {
        throw UsageError{QString::fromStdString(e.what())};
    }
}

QString checkedOutput(const QCommandLineParser& p, const QString& name) {
    const QString path = p.value(name);
    try {
        io::checkOutput(path);
    } catch (const io::FileError& e) {
        throw UsageError{QString::fromStdString(e.what())};
    }
    return path;
}

Progress::Progress(QString what, bool quiet) : m_what(std::move(what)), m_on(!quiet && ::isatty(2)) {}

void Progress::finish() {
    if (m_drawn) std::fputs("\r\033[K", stderr);
    m_drawn = false;
    m_on = false;
}

void Progress::show(const QString& text) {
    if (!m_on) return;
    const auto now = std::chrono::steady_clock::now();
    if (m_drawn && now - m_last < std::chrono::milliseconds(500)) return;
    m_last = now;
    m_drawn = true;
    std::fprintf(stderr, "\r\033[K%s: %s", qPrintable(m_what), qPrintable(text));
    std::fflush(stderr);
}

void Progress::steps(long long done, long long total) {
    if (total > 0)
        show(QString("%1 of %2 steps (%3%)").arg(done).arg(total).arg(100.0 * double(done) / double(total), 0, 'f', 0));
    else
        show(QString("%1 steps").arg(done));
}

QString requiredOutput(const QCommandLineParser& p, const QString& what, const QString& usage) {
    if (!p.isSet("output")) throw UsageError{"missing -o " + what + "; " + usage};
    return checkedOutput(p, "output");
}

QStringList parse(QCommandLineParser& p, const QStringList& args, const QString& usage, int positional) {
    p.addHelpOption();
    if (!p.parse(args)) throw UsageError{p.errorText()};
    if (p.isSet("help")) {
        // Qt's own first line names the executable's path and "[options]": ours says more
        const QString help = p.helpText();
        out() << "usage: " << usage << "\n\n" << help.mid(std::max<qsizetype>(0, help.indexOf("Options:")));
        out().flush();
        std::exit(0);
    }
    QStringList pos = p.positionalArguments();
    pos.removeFirst();   // the subcommand
    if (pos.size() != positional) throw UsageError{"usage: " + usage};
    return pos;
}

double positiveNumber(const QCommandLineParser& p, const QString& name, double fallback) {
    if (!p.isSet(name)) return fallback;
    bool ok = false;
    const double v = p.value(name).toDouble(&ok);
    if (!ok || !std::isfinite(v) || v <= 0)
        throw UsageError{QString("--%1 must be a positive number, got '%2'").arg(name, p.value(name))};
    return v;
}

int positiveInt(const QCommandLineParser& p, const QString& name, int fallback, int maxValue) {
    if (!p.isSet(name)) return fallback;
    bool ok = false;
    const long long v = p.value(name).toLongLong(&ok);
    if (!ok || v < 1 || v > maxValue)
        throw UsageError{QString("--%1 must be an integer in 1..%2, got '%3'").arg(name).arg(maxValue).arg(p.value(name))};
    return int(v);
}

QString figureList(const QString& sep) {
    QStringList names;
    for (const std::string& n : scenes::figureNames()) names << QString::fromStdString(n);
    return names.join(sep);
}

void applyThreads(World& w, const QCommandLineParser& p) {
    if (!p.isSet("threads")) return;
    Params prm = w.params();
    prm.threads = positiveInt(p, "threads", 1, 256);
    w.setParams(prm);
}

void relaxFor(World& w, const QCommandLineParser& p, const QString& name) {
    if (!p.isSet("steps")) return;
    const int steps = positiveInt(p, "steps", 1, 100'000'000);
    Progress progress("relax", false);
    const RunReport run = runGuarded(w, steps, {}, progress.stepper(steps));
    progress.finish();
    if (run.failed) throw Diverged{name + ": " + QString::fromStdString(run.error) + "; nothing written"};
}

double peakMemoryMiB() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_maxrss) / 1024.0;   // Linux reports KiB
}

}  // namespace surfel::app::cli
