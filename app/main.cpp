// SPDX-License-Identifier: GPL-3.0-or-later
// surfel with a subcommand runs headless (see cli.h); without one it opens
// the editor on the given scene or on the embedded default.
#include "cli.h"
#include "main_window.h"
#include "model/io/safe_file.h"

#include <QApplication>
#include <QBuffer>
#include <QCoreApplication>
#include <QFile>
#include <QFileInfo>
#include <QScreen>
#include <QSurfaceFormat>
#include <QTimer>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "views/particle_view.h"

namespace {

bool haveDisplay() {
    return std::getenv("DISPLAY") || std::getenv("WAYLAND_DISPLAY") || std::getenv("QT_QPA_PLATFORM");
}

/// `:default`, `:weld`, ...: a scene embedded in the executable.
bool isEmbeddedScene(const char* arg) {
    return arg[0] == ':' && QFile::exists(QString(":/scenes/%1.surfel").arg(QString::fromLocal8Bit(arg + 1)));
}

}  // namespace

int main(int argc, char** argv) {
    // a subcommand, an option, or a word that names no file: the command line
    if (argc > 1 && (surfel::app::isCommandWord(QString::fromLocal8Bit(argv[1])) || argv[1][0] == '-' ||
                     (!isEmbeddedScene(argv[1]) && !QFileInfo::exists(QString::fromLocal8Bit(argv[1]))))) {
        QCoreApplication app(argc, argv);
        QCoreApplication::setApplicationName("surfel");
        QCoreApplication::setApplicationVersion(SURFEL_VERSION);
        return surfel::app::runCli(QCoreApplication::arguments());
    }
    if (!haveDisplay()) {
        std::fputs("surfel: no display to open the editor on. Run it under a virtual X server\n"
                   "  (xvfb-run -a surfel [SCENE]), or offscreen (QT_QPA_PLATFORM=offscreen surfel [SCENE]),\n"
                   "  or use the headless commands: surfel --help\n",
                   stderr);
        return 2;
    }
    QApplication::setAttribute(Qt::AA_ShareOpenGLContexts);   // views survive reparenting
    QSurfaceFormat::setDefaultFormat(surfel::views::viewFormat());
    QApplication app(argc, argv);
    surfel::model::io::installSignalCleanup();   // a save or export cut short by Ctrl-C or a kill leaves no staging files
    QApplication::setApplicationName("surfel");
    QApplication::setOrganizationName("Surfel");
    QApplication::setApplicationVersion(SURFEL_VERSION);
    surfel::app::MainWindow window(argc > 1 ? QString::fromLocal8Bit(argv[1]) : QString());
    // the default size on a small screen, e.g. 1366x768: the whole window on it
    // (a size restored from the last session was fitted already)
    if (const QScreen* screen = window.screen()) window.resize(window.size().boundedTo(screen->availableSize()));
    window.show();
    // a session that crashed left its unsaved work: offer it once the window is up
    if (!std::getenv("SURFEL_SCREENSHOT")) QTimer::singleShot(0, &window, [&window] { window.offerRecovery(); });
    // SURFEL_SCREENSHOT=file.png: grab the window after a few seconds of
    // simulation and quit (how the README's screenshot is made)
    if (const char* shot = std::getenv("SURFEL_SCREENSHOT")) {
        const QString path = QString::fromLocal8Bit(shot);
        QTimer::singleShot(3000, &window, [&window, path] {
            QByteArray png;   // staged like every other file the editor writes
            QBuffer buffer(&png);
            buffer.open(QIODevice::WriteOnly);
            window.grab().save(&buffer, "PNG");
            try {
                surfel::model::io::writeFileAtomically(path, png);
            } catch (const surfel::model::io::FileError& e) {
                std::fprintf(stderr, "surfel: %s\n", e.what());
            }
            std::fprintf(stderr, "surfel: screenshot %s after %llu solver steps\n", qPrintable(path),
                         (unsigned long long)window.document().host().steps());
            QApplication::quit();
        });
    }
    return app.exec();
}
