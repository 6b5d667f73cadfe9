// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Meshes out and in through assimp: export of triangulated particle
/// surfaces, import of meshes and point sets (their vertices).

#include "../triangulate.h"
#include "safe_file.h"

#include <QString>
#include <stdexcept>

namespace surfel::model::io {

/// A mesh file that cannot be read or written; what() names the file.
class MeshError : public FileError {
public:
    using FileError::FileError;
};

/// Formats we write, by assimp id, with their usual file extensions.
struct MeshFormat {
    const char* id;          ///< exporter id: objnomtl, ply, plyb, stl, stlb, gltf2, glb2, collada, 3mf
    const char* extension;   ///< without the dot
    const char* description;
};
const std::vector<MeshFormat>& meshFormats();
/// The format for a path's extension (".ply" is ASCII PLY), or nullptr.
const MeshFormat* formatForPath(const QString& path);

/// True when the path names a file importPoints or importMesh reads by its
/// extension: any format assimp imports, or point text (isPointTextPath).
bool isMeshPath(const QString& path);
/// True for the extensions of points as text columns: .xyz, .txt, .pwn
/// (CGAL's points with normals), .xyzn and .xyzrgb.
bool isPointTextPath(const QString& path);

/// Writes the mesh (unused vertices dropped, unit normals, colours when the
/// mesh has them) in `formatId`, or in the format of the path's extension
/// when formatId is empty. Files are staged beside the target and renamed
/// over it only when whole (see safe_file.h), so a failure leaves the old
/// file. PLY and OBJ switch to double precision where float32 cannot hold
/// the model to 1e-6 of its size; the other formats refuse such a model.
void exportMesh(const Mesh& m, const QString& path, const QString& formatId = {});

/// Reads every mesh of a file into one (triangulated, identical vertices
/// joined). Point clouds (no faces) give vertices only.
/// assimp reads in a child process, so a reader that aborts or hangs on a
/// damaged file (assimp 5.2 has both) gives an error instead.
Mesh importMesh(const QString& path);

/// A point set: the vertices of any mesh file assimp reads (PLY and OBJ point
/// clouds included, with their normals and colours), the vertices of an OFF
/// or NOFF file (read here: assimp refuses an OFF without faces, as point
/// sets are often given), or point text (isPointTextPath: "x y z",
/// "x y z nx ny nz", "x y z r g b" or "x y z nx ny nz r g b" per line, '#'
/// comments; six columns are colours when they read as colours, see
/// looksLikeColours). Normals and colours come along when every point has them.
Mesh importPoints(const QString& path);
/// The columns a point set was read with, as a user would name them ("x y z nx ny nz").
QString pointColumns(const Mesh& points);

/// A closed, edge-manifold, consistently wound mesh for the solid tools
/// (polyhedron); anything else is an error naming the defect.
Mesh importSolid(const QString& path);

}  // namespace surfel::model::io
