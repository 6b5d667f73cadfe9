// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// The point set readers behind importPoints (mesh_io.h) that do not go
/// through assimp: text columns, the vertices of OFF files and of PLY files.
/// Each names the file and the problem in a MeshError; the readers that
/// return nullopt leave a layout they do not read to assimp.

#include "mesh_io.h"

#include <optional>

namespace surfel::model::io::points {

/// "x y z", "x y z nx ny nz", "x y z r g b" or "x y z nx ny nz r g b" a line.
Mesh readText(const QString& path);
/// The vertices of an OFF or NOFF file (faces skipped; assimp refuses an OFF
/// without faces, as point sets are often given); nullopt for other
/// keywords (COFF, binary OFF).
std::optional<Mesh> readOff(const QString& path);
/// The vertex element of a PLY file, ASCII or binary of either byte order:
/// x y z, and nx ny nz and red green blue where present (assimp 5.2 reads a
/// binary body whose first byte is a line feed a byte off, as it read
/// CGAL's oni.ply);
/// nullopt where the vertex element holds a list, or, with `cloudsOnly`,
/// where the file has faces.
std::optional<Mesh> readPly(const QString& path, bool cloudsOnly = false);
/// Bytes one PLY scalar type takes in a binary file, 0 when unknown.
int plyTypeSize(const QByteArray& type);

}  // namespace surfel::model::io::points
