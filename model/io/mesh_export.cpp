// SPDX-License-Identifier: GPL-3.0-or-later
// Mesh export: PLY and OBJ written here (double precision where float32
// cannot hold the model), the other formats through assimp into staged files.
#include "mesh_io.h"

#include "safe_file.h"

#include <Eigen/Geometry>
#include <QFile>
#include <QFileInfo>
#include <assimp/Exporter.hpp>
#include <assimp/IOStream.hpp>
#include <assimp/IOSystem.hpp>
#include <assimp/scene.h>
#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <memory>

namespace surfel::model::io {

namespace {

[[noreturn]] void fail(const QString& path, const QString& what) {
    throw MeshError((path + ": " + what).toStdString());
}

/// The mesh as written: only vertices that faces use, unit normals (the
/// particle normal when it agrees with the faces, else the area-weighted
/// face normal, as for unoriented particles), checked to be finite.
Mesh compact(const Mesh& m, const QString& path) {
    if (m.faces.empty()) fail(path, "nothing to export: the surface has no triangles");
    std::vector<int> remap(m.vertices.size(), -1);
    std::vector<Vec3> faceSum(m.vertices.size(), Vec3::Zero());
    Mesh out;
    for (const Face& f : m.faces) {
        const Vec3 cr = (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]);
        Face g;
        for (int c = 0; c < 3; ++c) {
            const int v = f[c];
            faceSum[v] += cr;
            if (remap[v] < 0) {
                remap[v] = int(out.vertices.size());
                if (!m.vertices[v].allFinite()) fail(path, "the surface has a non-finite vertex");
                out.vertices.push_back(m.vertices[v]);
                if (v < int(m.colours.size())) out.colours.push_back(m.colours[v]);
            }
            g[c] = remap[v];
        }
        out.faces.push_back(g);
    }
    out.normals.resize(out.vertices.size());
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
        if (remap[v] < 0) continue;
        Vec3 n = faceSum[v];
        if (v < m.normals.size() && m.normals[v].dot(n) > 0) n = m.normals[v];
        out.normals[remap[v]] = n.squaredNorm() > 0 && n.allFinite() ? n.normalized() : Vec3::UnitZ();
    }
    if (out.colours.size() != out.vertices.size()) out.colours.clear();
    return out;
}

/// An aiScene with one mesh, one material and a root node (the minimum
/// assimp's exporters accept). Owns its arrays the way assimp frees them.
std::unique_ptr<aiScene> buildScene(const Mesh& m) {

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
    const std::size_t nv = m.vertices.size();
    mesh->mNumVertices = unsigned(nv);
    mesh->mVertices = new aiVector3D[nv];
    mesh->mNormals = new aiVector3D[nv];
    if (!m.colours.empty()) mesh->mColors[0] = new aiColor4D[nv];
    for (std::size_t k = 0; k < nv; ++k) {
        const Vec3 &p = m.vertices[k], &n = m.normals[k];
        mesh->mVertices[k] = aiVector3D(ai_real(p.x()), ai_real(p.y()), ai_real(p.z()));
        mesh->mNormals[k] = aiVector3D(ai_real(n.x()), ai_real(n.y()), ai_real(n.z()));
        if (!m.colours.empty()) mesh->mColors[0][k] = aiColor4D(m.colours[k].x(), m.colours[k].y(), m.colours[k].z(), 1);
    }
    mesh->mNumFaces = unsigned(m.faces.size());
    mesh->mFaces = new aiFace[m.faces.size()];
    for (std::size_t f = 0; f < m.faces.size(); ++f) {
        mesh->mFaces[f].mNumIndices = 3;
        mesh->mFaces[f].mIndices = new unsigned[3];
        for (int c = 0; c < 3; ++c) mesh->mFaces[f].mIndices[c] = unsigned(m.faces[f][c]);
    }
    return scene;
}


/// True when every coordinate survives float32 to within 1e-6 of the model's
/// size (a model far from the origin does not: radius 5 at x = 1e9 has its
/// every x rounded to a multiple of 64).
bool singlePrecisionHolds(const Mesh& m) {
    Eigen::AlignedBox3d box;
    for (const Vec3& v : m.vertices) box.extend(v);
    const double tolerance = 1e-6 * box.diagonal().norm();
    for (const Vec3& v : m.vertices)
        for (int d = 0; d < 3; ++d)
            if (std::abs(double(float(v[d])) - v[d]) > tolerance) return false;
    return true;
}

/// Bytes out to a staged file in pieces of about a megabyte.
class Sink {
public:
    explicit Sink(StagedFile& f) : m_file(f) {}
    void put(const void* data, std::size_t bytes) {
        m_buffer.append(static_cast<const char*>(data), bytes);
        if (m_buffer.size() > (1u << 20)) flush();
    }
    [[gnu::format(printf, 2, 3)]] void print(const char* format, ...) {
        char line[512];
        va_list args;
        va_start(args, format);
        const int n = std::vsnprintf(line, sizeof line, format, args);
        va_end(args);
        put(line, std::size_t(std::clamp(n, 0, int(sizeof line) - 1)));
    }
    void flush() {
        m_file.write(m_buffer.data(), m_buffer.size());
        m_buffer.clear();
    }

private:
    StagedFile& m_file;
    std::string m_buffer;
};

std::uint8_t colourByte(float c) { return std::uint8_t(std::lround(std::clamp(c, 0.0f, 1.0f) * 255)); }

/// PLY written by us, ASCII or binary little-endian: assimp 5.2's binary PLY
/// exporter declares colours as uchar but writes floats, and it has no
/// double precision (ai_real is float in Debian's build).
void writePly(const Mesh& m, StagedFile& file, bool binary, bool doubles) {
    Sink out(file);
    const bool colours = !m.colours.empty();
    const char* type = doubles ? "double" : "float";
    out.print("ply\nformat %s 1.0\ncomment written by Surfel\nelement vertex %zu\n",
              binary ? "binary_little_endian" : "ascii", m.vertices.size());
    out.print("property %s x\nproperty %s y\nproperty %s z\n", type, type, type);
    out.print("property float nx\nproperty float ny\nproperty float nz\n");
    if (colours) out.print("property uchar red\nproperty uchar green\nproperty uchar blue\n");
    out.print("element face %zu\nproperty list uchar int vertex_indices\nend_header\n", m.faces.size());
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
        const Vec3& p = m.vertices[v];
        const float n[3] = {float(m.normals[v].x()), float(m.normals[v].y()), float(m.normals[v].z())};
        if (binary) {   // x86-64 and aarch64 are little-endian
            if (doubles) {
                out.put(p.data(), 3 * sizeof(double));
            } else {
                const float xyz[3] = {float(p.x()), float(p.y()), float(p.z())};
                out.put(xyz, sizeof xyz);
            }
            out.put(n, sizeof n);
            if (colours) {
                const std::uint8_t rgb[3] = {colourByte(m.colours[v].x()), colourByte(m.colours[v].y()), colourByte(m.colours[v].z())};
                out.put(rgb, 3);
            }
            continue;
        }
        if (doubles) out.print("%.17g %.17g %.17g", p.x(), p.y(), p.z());
        else out.print("%.9g %.9g %.9g", double(float(p.x())), double(float(p.y())), double(float(p.z())));
        out.print(" %.9g %.9g %.9g", double(n[0]), double(n[1]), double(n[2]));
        if (colours) out.print(" %d %d %d", colourByte(m.colours[v].x()), colourByte(m.colours[v].y()), colourByte(m.colours[v].z()));
        out.put("\n", 1);
    }
    for (const Face& face : m.faces) {
        if (binary) {
            const std::uint8_t three = 3;
            const std::int32_t idx[3] = {face[0], face[1], face[2]};
            out.put(&three, 1);
            out.put(idx, sizeof idx);
        } else {
            out.print("3 %d %d %d\n", face[0], face[1], face[2]);
        }
    }
    out.flush();
}

/// Wavefront OBJ written by us: assimp's exporter writes floats only, and
/// OBJ text can carry every digit of a double.
void writeObj(const Mesh& m, StagedFile& file, bool doubles) {
    Sink out(file);
    out.print("# written by Surfel\n# %zu vertices, %zu faces\no surface\n", m.vertices.size(), m.faces.size());
    const bool colours = !m.colours.empty();
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
        const Vec3& p = m.vertices[v];
        if (doubles) out.print("v %.17g %.17g %.17g", p.x(), p.y(), p.z());
        else out.print("v %.9g %.9g %.9g", double(float(p.x())), double(float(p.y())), double(float(p.z())));
        if (colours) out.print(" %.4g %.4g %.4g", double(m.colours[v].x()), double(m.colours[v].y()), double(m.colours[v].z()));
        out.put("\n", 1);
    }
    for (const Vec3& n : m.normals) out.print("vn %.9g %.9g %.9g\n", double(float(n.x())), double(float(n.y())), double(float(n.z())));
    for (const Face& f : m.faces) out.print("f %d//%d %d//%d %d//%d\n", f[0] + 1, f[0] + 1, f[1] + 1, f[1] + 1, f[2] + 1, f[2] + 1);
    out.flush();
}

/// assimp's file access redirected into staging files: every file an
/// exporter opens (glTF's .bin too) is written beside its target under a
/// temporary name, and every write's result is kept.
class StagingStream : public Assimp::IOStream {
public:
    explicit StagingStream(StagedFile& f) : m_file(f) {}
    size_t Read(void*, size_t, size_t) override { return 0; }
    size_t Write(const void* data, size_t size, size_t count) override {
        return m_file.write(data, size * count) ? count : 0;
    }
    aiReturn Seek(size_t offset, aiOrigin origin) override {
        const qint64 base = origin == aiOrigin_SET ? 0 : origin == aiOrigin_CUR ? m_file.position() : m_file.extent();
        return m_file.seek(base + qint64(offset)) ? aiReturn_SUCCESS : aiReturn_FAILURE;
    }
    size_t Tell() const override { return size_t(m_file.position()); }
    size_t FileSize() const override { return size_t(m_file.extent()); }
    void Flush() override {}

private:
    StagedFile& m_file;
};

class StagingIoSystem : public Assimp::IOSystem {
public:
    explicit StagingIoSystem(StagedWrite& w) : m_write(w) {}
    bool Exists(const char* path) const override { return QFileInfo::exists(QString::fromLocal8Bit(path)); }
    char getOsSeparator() const override { return '/'; }
    Assimp::IOStream* Open(const char* path, const char* mode) override {
        if (std::strchr(mode, 'r')) return nullptr;   // exporters only write
        const QString p = QString::fromLocal8Bit(path);
        if (StagedFile* f = m_write.staged(p)) return new StagingStream(*f);
        return new StagingStream(m_write.stage(p));
    }
    void Close(Assimp::IOStream* s) override { delete s; }

private:
    StagedWrite& m_write;
};

quint32 little(const QByteArray& b, qsizetype at, int bytes) {
    quint32 v = 0;
    for (int k = bytes - 1; k >= 0; --k) v = v << 8 | quint8(b[at + k]);
    return v;
}

/// A 3MF archive as assimp wrote it holds its model. assimp's 3MF exporter
/// writes the zip by file name, past any IOSystem, and reports no failed
/// write; on a full disk its zip library drops the entry that failed and
/// finishes a valid archive without it. So the archive's central directory
/// is read back: the model and its two companions must be there, whole.
bool archiveIsWhole(const QString& path) {
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly) || f.size() < 22 || f.size() > (qint64(1) << 31)) return false;
    const QByteArray zip = f.readAll();
    const qsizetype end = zip.size() - 22;   // the end record, 22 bytes when the archive has no comment (ours has none)
    if (zip.mid(end, 4) != QByteArray("PK\x05\x06", 4)) return false;
    const quint32 entries = little(zip, end + 10, 2), size = little(zip, end + 12, 4), offset = little(zip, end + 16, 4);
    if (qint64(offset) + size > end) return false;
    QStringList names;
    for (qsizetype at = offset; names.size() < int(entries);) {
        if (at + 46 > end || zip.mid(at, 4) != QByteArray("PK\x01\x02", 4)) return false;
        const quint32 packed = little(zip, at + 20, 4), nameLength = little(zip, at + 28, 2);
        const quint32 extra = little(zip, at + 30, 2), comment = little(zip, at + 32, 2), local = little(zip, at + 42, 4);
        if (qint64(local) + 30 + packed > offset) return false;   // the entry's data lies before the directory
        names << QString::fromLatin1(zip.mid(at + 46, nameLength));
        at += 46 + nameLength + extra + comment;
    }
    return names.contains("3D/3DModel.model") && names.contains("[Content_Types].xml") && names.contains("_rels/.rels");
}

void exportStaged(const Mesh& out, StagedWrite& staged, const QString& path, const QString& id) {
    const bool doubles = !singlePrecisionHolds(out);
    if (doubles && id != "ply" && id != "plyb" && id != "objnomtl")
        fail(path, "the model lies too far from the origin for this format's single precision (an error above 1e-6 "
                   "of its size); export PLY or OBJ, which keep double precision, or move the model nearer the origin");
    if (id == "ply" || id == "plyb") {
        writePly(out, staged.stage(staged.target()), id == "plyb", doubles);
    } else if (id == "objnomtl") {
        writeObj(out, staged.stage(staged.target()), doubles);
    } else {
        const std::unique_ptr<aiScene> scene = buildScene(out);
        Assimp::Exporter exporter;
        exporter.SetIOHandler(new StagingIoSystem(staged));   // the exporter owns and deletes it
        // 3MF is written by name: it gets the staging file's own name
        const QString name = id == "3mf" ? staged.stage(staged.target()).tempPath() : staged.target();
        if (exporter.Export(scene.get(), id.toStdString(), QFile::encodeName(name).toStdString()) != AI_SUCCESS) {
            const QString why = staged.writeError();   // the disk's reason rather than assimp's "failed to write"
            fail(path, why.isEmpty() ? QString("export failed: ") + exporter.GetErrorString() : "cannot write: " + why);
        }
        if (id == "3mf") {
            StagedFile& f = *staged.staged(staged.target());
            f.external = f.extent() == 0;
            if (!archiveIsWhole(f.tempPath()))
                fail(path, "cannot write: the 3MF archive came out incomplete (no space left on device, or past a file size limit)");
        }
    }
    staged.commit();
}

}  // namespace

const std::vector<MeshFormat>& meshFormats() {
    static const std::vector<MeshFormat> formats = {
        {"objnomtl", "obj", "Wavefront OBJ"},   {"ply", "ply", "PLY (ASCII)"},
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
    try {
        StagedWrite staged(path);   // a folder or a read-only file at the path: refused before the work
        exportStaged(compact(m, path), staged, path, id);
    } catch (const MeshError&) {
        throw;
    } catch (const FileError& e) {
        throw MeshError(e.what());
    }
}

}  // namespace surfel::model::io
