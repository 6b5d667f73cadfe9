// SPDX-License-Identifier: GPL-3.0-or-later
#include "mesh_io.h"

#include <Eigen/Geometry>
#include <QFileInfo>
#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <cmath>
#include <cstdio>
#include <memory>
#include <unordered_map>
#include <unistd.h>

namespace surfel::model::io {

namespace {

[[noreturn]] void fail(const QString& path, const QString& what) {
    throw MeshError((path + ": " + what).toStdString());
}

/// An aiScene with one mesh, one material and a root node (the minimum
/// assimp's exporters accept). Owns its arrays the way assimp frees them.
std::unique_ptr<aiScene> buildScene(const Mesh& m, const QString& path) {
    std::vector<int> remap(m.vertices.size(), -1);
    std::vector<int> used;
    for (const Face& f : m.faces)
        for (int v : f)
            if (remap[v] < 0) {
                remap[v] = int(used.size());
                used.push_back(v);
            }
    if (m.faces.empty()) fail(path, "nothing to export: the surface has no triangles");

    // vertex normals: the particle normal when it agrees with the faces,
    // else the area-weighted face normal (unoriented particles)
    std::vector<Vec3> faceSum(m.vertices.size(), Vec3::Zero());
    for (const Face& f : m.faces) {
        const Vec3 cr = (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]);
        for (int v : f) faceSum[v] += cr;
    }

    auto scene = std::make_unique<aiScene>();
    // root -> one child holding the mesh: 3MF's exporter only writes child nodes
    scene->mRootNode = new aiNode("surfel");
    aiNode* child = new aiNode("surface");
    child->mParent = scene->mRootNode;
    child->mNumMeshes = 1;
    child->mMeshes = new unsigned[1]{0};
    scene->mRootNode->mNumChildren = 1;
    scene->mRootNode->mChildren = new aiNode*[1]{child};
    scene->mNumMaterials = 1;
    scene->mMaterials = new aiMaterial*[1]{new aiMaterial};
    aiString name("surface");
    scene->mMaterials[0]->AddProperty(&name, AI_MATKEY_NAME);
    scene->mNumMeshes = 1;
    scene->mMeshes = new aiMesh*[1]{new aiMesh};
    aiMesh* mesh = scene->mMeshes[0];
    mesh->mName = "surface";
    mesh->mMaterialIndex = 0;
    mesh->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
    mesh->mNumVertices = unsigned(used.size());
    mesh->mVertices = new aiVector3D[used.size()];
    mesh->mNormals = new aiVector3D[used.size()];
    for (std::size_t k = 0; k < used.size(); ++k) {
        const Vec3& p = m.vertices[used[k]];
        if (!p.allFinite()) fail(path, "the surface has a non-finite vertex");
        Vec3 n = faceSum[used[k]];
        if (used[k] < int(m.normals.size()) && m.normals[used[k]].dot(n) > 0) n = m.normals[used[k]];
        n = n.squaredNorm() > 0 ? n.normalized() : Vec3::UnitZ();
        mesh->mVertices[k] = aiVector3D(ai_real(p.x()), ai_real(p.y()), ai_real(p.z()));
        mesh->mNormals[k] = aiVector3D(ai_real(n.x()), ai_real(n.y()), ai_real(n.z()));
    }
    mesh->mNumFaces = unsigned(m.faces.size());
    mesh->mFaces = new aiFace[m.faces.size()];
    for (std::size_t f = 0; f < m.faces.size(); ++f) {
        mesh->mFaces[f].mNumIndices = 3;
        mesh->mFaces[f].mIndices = new unsigned[3];
        for (int c = 0; c < 3; ++c) mesh->mFaces[f].mIndices[c] = unsigned(remap[m.faces[f][c]]);
    }
    return scene;
}

/// Merges vertices at exactly the same position. Formats such as STL store
/// each triangle's corners separately (with face normals, so assimp's own
/// joining keeps them apart); topology needs them shared.
Mesh weldVertices(const Mesh& in) {
    struct Hash {
        std::size_t operator()(const std::array<double, 3>& a) const {
            std::size_t h = 0;
            for (double d : a) h = h * 1000003u ^ std::hash<double>()(d);
            return h;
        }
    };
    std::unordered_map<std::array<double, 3>, int, Hash> index;
    std::vector<int> remap(in.vertices.size());
    Mesh out;
    for (std::size_t v = 0; v < in.vertices.size(); ++v) {
        const Vec3& p = in.vertices[v];
        auto [it, added] = index.try_emplace({p.x(), p.y(), p.z()}, int(out.vertices.size()));
        if (added) {
            out.vertices.push_back(p);
            if (!in.normals.empty()) out.normals.push_back(in.normals[v]);
        }
        remap[v] = it->second;
    }
    for (const Face& f : in.faces) {
        const Face g{remap[f[0]], remap[f[1]], remap[f[2]]};
        if (g[0] != g[1] && g[1] != g[2] && g[0] != g[2]) out.faces.push_back(g);
    }
    return out;
}

}  // namespace

const std::vector<MeshFormat>& meshFormats() {
    static const std::vector<MeshFormat> formats = {
        {"obj", "obj", "Wavefront OBJ"},   {"ply", "ply", "PLY (ASCII)"},
        {"plyb", "ply", "PLY (binary)"},   {"stl", "stl", "STL (ASCII)"},
        {"stlb", "stl", "STL (binary)"},   {"gltf2", "gltf", "glTF 2"},
        {"glb2", "glb", "glTF 2 (binary)"}, {"collada", "dae", "COLLADA"},
        {"3mf", "3mf", "3MF"},
    };
    return formats;
}

const MeshFormat* formatForPath(const QString& path) {
    const QString ext = QFileInfo(path).suffix().toLower();
    for (const MeshFormat& f : meshFormats())
        if (ext == f.extension) return &f;   // the first per extension is the ASCII variant
    return nullptr;
}

void exportMesh(const Mesh& m, const QString& path, const QString& formatId) {
    QString id = formatId;
    if (id.isEmpty()) {
        const MeshFormat* f = formatForPath(path);
        if (!f) fail(path, "unknown mesh extension (use .obj, .ply, .stl, .gltf, .glb, .dae or .3mf)");
        id = f->id;
    }
    bool known = false;
    for (const MeshFormat& f : meshFormats()) known = known || id == f.id;
    if (!known) fail(path, "unknown mesh format '" + id + "'");
    const std::unique_ptr<aiScene> scene = buildScene(m, path);

    const QFileInfo target(path);
    const QString temp = target.absolutePath() + "/." + target.fileName() + ".part" + QString::number(getpid());
    Assimp::Exporter exporter;
    if (exporter.Export(scene.get(), id.toStdString(), temp.toStdString()) != AI_SUCCESS) {
        std::remove(temp.toLocal8Bit().constData());
        fail(path, QString("export failed: ") + exporter.GetErrorString());
    }
    if (std::rename(temp.toLocal8Bit().constData(), path.toLocal8Bit().constData()) != 0) {
        std::remove(temp.toLocal8Bit().constData());
        fail(path, "cannot write the file");
    }
}

Mesh importMesh(const QString& path) {
    if (!QFileInfo::exists(path)) fail(path, "no such file");
    Assimp::Importer importer;
    // Read without post-processing and validate first: assimp's importers can
    // return inconsistent scenes for truncated files (a binary PLY promising
    // more faces than it holds crashed its Triangulate step).
    const aiScene* scene = importer.ReadFile(path.toStdString(), aiProcess_ValidateDataStructure);
    if (scene) scene = importer.ApplyPostProcessing(aiProcess_Triangulate | aiProcess_SortByPType);
    if (!scene) fail(path, QString("cannot read mesh: ") + importer.GetErrorString());
    Mesh out;
    for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
        const aiMesh* mesh = scene->mMeshes[mi];
        const int base = int(out.vertices.size());
        for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
            const aiVector3D& p = mesh->mVertices[v];
            const Vec3 x(p.x, p.y, p.z);
            if (!x.allFinite()) fail(path, QString("vertex %1 is not finite").arg(base + int(v)));
            out.vertices.push_back(x);
            if (mesh->HasNormals()) out.normals.push_back(Vec3(mesh->mNormals[v].x, mesh->mNormals[v].y, mesh->mNormals[v].z));
        }
        for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
            const aiFace& face = mesh->mFaces[f];
            if (face.mNumIndices != 3) continue;   // points and lines of a point set
            Face t;
            for (int c = 0; c < 3; ++c) {
                if (face.mIndices[c] >= mesh->mNumVertices) fail(path, "a face index is out of range");
                t[c] = base + int(face.mIndices[c]);
            }
            out.faces.push_back(t);
        }
    }
    if (out.normals.size() != out.vertices.size()) out.normals.clear();
    if (out.vertices.empty()) fail(path, "the file holds no vertices");
    return weldVertices(out);
}

}  // namespace surfel::model::io
