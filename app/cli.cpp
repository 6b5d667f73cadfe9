// SPDX-License-Identifier: GPL-3.0-or-later
#include "cli.h"

#include "cli_support.h"
#include "model/io/safe_file.h"

#include <QCoreApplication>
#include <cstdio>
#include <vector>

namespace surfel::app {

using namespace cli;
using namespace surfel::model;

namespace {

struct Command {
    const char* name;
    int (*run)(const QStringList&);
};

/// The one list of subcommands: main decides by it whether a word is a
/// command or a scene to open in the editor.
const std::vector<Command>& commands() {
    static const std::vector<Command> list = {
        {"new", cmdNew},       {"relax", cmdRelax}, {"run", cmdRun},       {"info", cmdInfo},
        {"export", cmdExport}, {"fit", cmdFit},     {"render", cmdRender},
    };
    return list;
}

}  // namespace

bool isCommandWord(const QString& word) {
    if (word == "--help" || word == "-h" || word == "--version" || word == "-v") return true;
    for (const Command& c : commands())
        if (word == c.name) return true;
    return false;
}

int runCli(const QStringList& args) {
    io::installSignalCleanup();   // Ctrl-C mid-write leaves no staging files
    const QString usage =
        "usage: surfel [SCENE]          open the editor (on the embedded default scene without SCENE)\n"
        "       surfel <command> ...    headless:\n"
        "  new sheet|sphere|cylinder|torus [--count N] [--r0 R] [--noise A] -o SCENE\n"
        "  new " + figureList("|") + " -o SCENE      (the paper's figure scenes)\n"
        "  relax SCENE --steps N [-o OUT] [--threads T]\n"
        "  run SCENE [--steps N] -o OUT   play the scene's timeline to its end\n"
        "  info SCENE|MESH [--json]\n"
        "  export SCENE -o MESH [--format F] [--steps N] [--heat-colours] [--subdivide discs|loop] [--scale S]\n"
        "  fit POINTS -o MESH|SCENE [--open|--closed] [--spacing R] [--max-gap G] [--report REPORT.json]\n"
        "  render SCENE -o out.png [--mode points|axes|discs|wireframe|flat|smooth] [--size WxH]\n"
        "         [--steps N] [--camera YAW,PITCH[,ZOOM]] [--no-solids]\n"
        "SCENE may be ':default' or a figure scene embedded in surfel: ':" + figureList("', ':") + "'.\n"
        "surfel COMMAND --help describes a command; surfel --version prints the version.\n";
    if (args.size() < 2 || args[1] == "--help" || args[1] == "-h") {
        (args.size() < 2 ? std::fputs(qPrintable(usage), stderr) : std::fputs(qPrintable(usage), stdout));
        return args.size() < 2 ? kBadInput : 0;
    }
    if (args[1] == "--version" || args[1] == "-v") {
        out() << "surfel " << QCoreApplication::applicationVersion() << "\n";
        return 0;
    }
    try {
        for (const Command& c : commands())
            if (args[1] == c.name) return c.run(args);
        throw UsageError{QString("'%1' is neither a command nor a scene file; run 'surfel --help'").arg(args[1])};
    } catch (const UsageError& e) {
        std::fprintf(stderr, "surfel: %s\n", qPrintable(e.message));
        return kBadInput;
    } catch (const Diverged& e) {
        std::fprintf(stderr, "surfel: %s\n", qPrintable(e.message));
        return kDiverged;
    } catch (const io::FileError& e) {   // a write that failed after the work (disk full): nothing is left half-written
        std::fprintf(stderr, "surfel: %s\n", e.what());
        return kBadInput;
    }
}

}  // namespace surfel::app

