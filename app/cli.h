// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// The headless command line: `surfel new|relax|info ...`.
/// Exit codes: 0 success, 2 bad input (one line on stderr naming the file
/// and the problem), 1 internal failure.

#include <QStringList>

namespace surfel::app {

int runCli(const QStringList& args);

/// True for a subcommand or a command-line option (--help, --version):
/// main runs the command line for these, the editor for anything else.
bool isCommandWord(const QString& word);

}  // namespace surfel::app
