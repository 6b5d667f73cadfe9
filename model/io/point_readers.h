// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// The point set readers behind importPoints (mesh_io.h) that do not go
/// through assimp: text columns, the vertices of OFF files and of PLY files.
/// Each names the file and the problem in a MeshError; the readers that
/// return nullopt leave a layout they do not read to assimp.

#include "mesh_io.h"

#include <QFile>
#include <optional>
#include <vector>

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

/// One property of a PLY element: a scalar, or a list with its count's type.
struct PlyProperty {
    QByteArray name, type, countType;
    bool list = false;
};
struct PlyElement {
    QByteArray name;
    qint64 count = 0;
    std::vector<PlyProperty> properties;
};
struct PlyHeader {
    enum Format { Ascii, LittleEndian, BigEndian } format = Ascii;
    std::vector<PlyElement> elements;
    qint64 bodyStart = 0;
};

/// Reads a PLY header from the start of `f`, leaving `f` at the body;
/// anything but a well-formed header of PLY 1.0 is an error naming the line.
PlyHeader readPlyHeader(QFile& f, const QString& path);

}  // namespace surfel::model::io::points
