// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Scene files: versioned JSON (format "surfel-scene") holding parameters,
/// particles (ids, full state, flags), springs and solids. Written
/// through a staged write (safe_file.h) so a full disk, a crash or a kill
/// mid-save leaves the old file.

#include "../world.h"
#include "safe_file.h"

#include <QByteArray>
#include <QString>
#include <stdexcept>

namespace surfel::model::io {

/// 2: parameters in the scene's own units (Params::units: time in tau, the
/// orientation weights in epsilon of r / r0, inertia in mass r0^2). Version 1
/// files, in absolute units, are converted on reading and step as before.
constexpr int kSceneVersion = 2;
/// Coordinates beyond this are refused by every reader: the neighbour grid
/// and single-precision export break down long before double overflows.
constexpr double kMaxCoordinate = 1e12;

/// A file that cannot be read or does not hold a valid scene. what() names
/// the file and the problem in one line.
class SceneError : public FileError {
public:
    using FileError::FileError;
};

QByteArray serializeScene(const World& w);
/// Parses scene JSON; `name` is used in error messages.
World parseScene(const QByteArray& data, const QString& name);

/// Reads at most a quarter of the machine's memory, and refuses what is not
/// a regular file (a FIFO, /dev/zero) before reading a byte.
World loadScene(const QString& path);
void saveScene(const World& w, const QString& path);
/// Writes scene JSON made by serializeScene (see saveScene).
void saveSceneData(const QByteArray& data, const QString& path);

}  // namespace surfel::model::io
