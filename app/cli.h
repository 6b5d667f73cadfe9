// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// The headless command line: `surfel new|relax|info ...`.
/// Exit codes: 0 success, 2 bad input (one line on stderr naming the file
/// and the problem), 1 internal failure.

#include <QStringList>

namespace surfel::app {

int runCli(const QStringList& args);

}  // namespace surfel::app
