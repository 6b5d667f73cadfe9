// SPDX-License-Identifier: GPL-3.0-or-later
#include "cli.h"

#include <QCoreApplication>

int main(int argc, char** argv) {
    QCoreApplication app(argc, argv);
    QCoreApplication::setApplicationName("surfel");
    QCoreApplication::setApplicationVersion(SURFEL_VERSION);
    return surfel::app::runCli(QCoreApplication::arguments());
}
