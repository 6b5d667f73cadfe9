// SPDX-License-Identifier: GPL-3.0-or-later
// A process for test_recovery to kill with SIGKILL at random moments.
//   crash_helper saves FILE     saves two different scenes to FILE in turn, forever
//   crash_helper editor         the editor, editing its scene every few
//                               milliseconds with autosave on (the test sets
//                               SURFEL_RECOVERY_DIR and SURFEL_AUTOSAVE_MS)
// Each prints "ready" once its first file is complete.
#include "app/main_window.h"
#include "model/io/scene_file.h"
#include "model/scenes/generators.h"

#include <QApplication>
#include <QTimer>
#include <cstdio>
#include <cstring>

using namespace surfel;

namespace {

int saveForever(const QString& file) {
    const model::World a = model::scenes::hexSheet(3000), b = model::scenes::hexSheet(3100);
    for (long k = 0;; ++k) {
        model::io::saveScene(k % 2 ? b : a, file);
        if (k == 1) {
            std::puts("ready");
            std::fflush(stdout);
        }
    }
}

}  // namespace

int main(int argc, char** argv) {
    if (argc == 3 && !std::strcmp(argv[1], "saves")) {
        QCoreApplication app(argc, argv);
        return saveForever(QString::fromLocal8Bit(argv[2]));
    }
    if (argc != 2 || std::strcmp(argv[1], "editor")) {
        std::fputs("usage: crash_helper saves FILE | crash_helper editor\n", stderr);
        return 2;
    }
    QApplication app(argc, argv);
    app::MainWindow window;
    window.setAskBeforeClosing(false);
    window.show();
    QTimer edits;
    int made = 0;
    QObject::connect(&edits, &QTimer::timeout, &window, [&] {
        window.document().commit("add", [](model::World& w) {
            model::ParticleInit p;
            p.p = model::Vec3(0.1 * w.particles().size(), 0, 3);
            w.add(p);
        });
        if (++made == 3) {   // edits made: autosave now, then tell the test
            window.autosaveNow();
            window.autosaver().wait();
            std::puts("ready");
            std::fflush(stdout);
        }
    });
    edits.start(5);
    return app.exec();
}
