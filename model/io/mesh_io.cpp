// SPDX-License-Identifier: GPL-3.0-or-later
#include "mesh_io.h"

#include "scene_file.h"

#include <Eigen/Geometry>
#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>
#include <QTemporaryDir>
#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <limits>
#include <memory>
#include <unordered_map>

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

/// PLY written by us, ASCII or binary little-endian: assimp 5.2's binary PLY
/// exporter declares colours as uchar but writes floats.
void writePly(const Mesh& m, const QString& path, bool binary) {
    std::FILE* f = std::fopen(path.toLocal8Bit().constData(), "wb");
    if (!f) fail(path, "cannot write the file");
    const bool colours = !m.colours.empty();
    std::fprintf(f, "ply\nformat %s 1.0\ncomment written by Surfel\nelement vertex %zu\n",
                 binary ? "binary_little_endian" : "ascii", m.vertices.size());
    std::fputs("property float x\nproperty float y\nproperty float z\n"
               "property float nx\nproperty float ny\nproperty float nz\n", f);
    if (colours) std::fputs("property uchar red\nproperty uchar green\nproperty uchar blue\n", f);
    std::fprintf(f, "element face %zu\nproperty list uchar int vertex_indices\nend_header\n", m.faces.size());
    auto byte = [](float c) { return std::uint8_t(std::lround(std::clamp(c, 0.0f, 1.0f) * 255)); };
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
        const float xyz[6] = {float(m.vertices[v].x()), float(m.vertices[v].y()), float(m.vertices[v].z()),
                              float(m.normals[v].x()),  float(m.normals[v].y()),  float(m.normals[v].z())};
        if (binary) {
            std::fwrite(xyz, sizeof(float), 6, f);   // x86-64 and aarch64 are little-endian
            if (colours) {
                const std::uint8_t rgb[3] = {byte(m.colours[v].x()), byte(m.colours[v].y()), byte(m.colours[v].z())};
                std::fwrite(rgb, 1, 3, f);
            }
        } else {
            std::fprintf(f, "%.9g %.9g %.9g %.9g %.9g %.9g", xyz[0], xyz[1], xyz[2], xyz[3], xyz[4], xyz[5]);
            if (colours) std::fprintf(f, " %d %d %d", byte(m.colours[v].x()), byte(m.colours[v].y()), byte(m.colours[v].z()));
            std::fputc('\n', f);
        }
    }
    for (const Face& face : m.faces) {
        if (binary) {
            const std::uint8_t three = 3;
            const std::int32_t idx[3] = {face[0], face[1], face[2]};
            std::fwrite(&three, 1, 1, f);
            std::fwrite(idx, sizeof(std::int32_t), 3, f);
        } else {
            std::fprintf(f, "3 %d %d %d\n", face[0], face[1], face[2]);
        }
    }
    const bool ok = std::ferror(f) == 0;
    if (std::fclose(f) != 0 || !ok) fail(path, "writing failed (disk full?)");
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
            if (!in.colours.empty()) out.colours.push_back(in.colours[v]);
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

bool isMeshPath(const QString& path) {
    const QString ext = QFileInfo(path).suffix().toLower();
    if (ext.isEmpty()) return false;
    if (ext == "xyz" || ext == "txt") return true;
    return Assimp::Importer().IsExtensionSupported(("." + ext).toStdString());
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
    const Mesh out = compact(m, path);

    // Write into a fresh folder beside the target under the final name, then
    // rename the file (and side files such as glTF's .bin) into place: a
    // failure never leaves a half-written mesh where the old one was.
    const QFileInfo target(path);
    QTemporaryDir staging(target.absolutePath() + "/.surfel-export-XXXXXX");
    if (!staging.isValid()) fail(path, "cannot write in " + target.absolutePath());
    const QString temp = staging.filePath(target.fileName());
    if (id == "ply" || id == "plyb") {
        writePly(out, temp, id == "plyb");
    } else {
        const std::unique_ptr<aiScene> scene = buildScene(out);
        Assimp::Exporter exporter;
        if (exporter.Export(scene.get(), id.toStdString(), temp.toStdString()) != AI_SUCCESS)
            fail(path, QString("export failed: ") + exporter.GetErrorString());
    }
    for (const QFileInfo& f : QDir(staging.path()).entryInfoList(QDir::Files | QDir::Hidden)) {
        const QString dest = target.absolutePath() + "/" + f.fileName();
        if (std::rename(f.filePath().toLocal8Bit().constData(), dest.toLocal8Bit().constData()) != 0)
            fail(path, "cannot write " + dest);
    }
}

namespace {

/// Bytes one PLY scalar type takes in a binary file, 0 when unknown.
int plyTypeSize(const QByteArray& t) {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
    if (t == "double" || t == "float64") return 8;
    return 0;
}

/// Checks a PLY header before assimp sees the file. assimp 5.2 loops forever
/// on a header without end_header, allocates whatever count a header
/// declares, and silently returns the vertices present when a file holds
/// fewer than declared; each is a clear error here instead.
void checkPlyHeader(const QString& path) {
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly)) fail(path, "cannot open: " + f.errorString());
    const QByteArray head = f.read(1 << 20);
    // assimp takes "PLY" in any case as PLY (and loops on what follows "pLy")
    if (!head.left(3).toLower().startsWith("ply")) return;   // not PLY after all: assimp decides
    bool binary = false, haveFormat = false, ended = false;
    double minBytes = 0;           // the least the body can hold for the declared counts
    double elementCount = 0, elementBytes = 0;
    auto closeElement = [&] { minBytes += elementCount * elementBytes; };
    qsizetype at = 0, bodyStart = 0;
    for (int line = 1; !ended; ++line) {
        const qsizetype eol = head.indexOf('\n', at);
        if (eol < 0) fail(path, "the PLY header has no end_header line (truncated or not PLY)");
        const QByteArray raw = head.mid(at, eol - at).trimmed();
        at = eol + 1;
        const QList<QByteArray> w = raw.simplified().split(' ');
        const QByteArray& key = w[0];
        if (line == 1) {
            if (raw != "ply") fail(path, "the first line is not 'ply'");
        } else if (key == "end_header") {
            ended = true;
            bodyStart = at;
        } else if (key == "format") {
            if (w.size() < 3) fail(path, "the PLY format line is incomplete");
            if (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian")
                fail(path, "unknown PLY format '" + QString(w[1]) + "'");
            if (w[2] != "1.0") fail(path, "unsupported PLY version " + QString(w[2]) + " (only 1.0 exists)");
            binary = w[1] != "ascii";
            haveFormat = true;
        } else if (key == "element") {
            closeElement();
            bool ok = false;
            elementCount = w.size() == 3 ? w[2].toDouble(&ok) : 0;
            if (!ok || elementCount < 0 || elementCount != std::floor(elementCount))
                fail(path, QString("PLY header line %1: the element has no valid count").arg(line));
            elementBytes = 0;
        } else if (key == "property") {
            // a scalar takes its size in binary and at least two characters ("0 ") in ASCII;
            // a list at least its count
            const bool list = w.size() >= 2 && w[1] == "list";
            const int size = plyTypeSize(list ? (w.size() > 2 ? w[2] : QByteArray()) : (w.size() > 1 ? w[1] : QByteArray()));
            if (size == 0) fail(path, QString("PLY header line %1: a property of unknown type").arg(line));
            elementBytes += binary ? size : 2;
        } else if (key != "comment" && key != "obj_info" && !raw.isEmpty()) {
            fail(path, QString("PLY header line %1 is not a PLY header line").arg(line));
        }
    }
    closeElement();
    if (!haveFormat) fail(path, "the PLY header has no format line");
    const double body = double(f.size()) - double(bodyStart);
    if (minBytes > body + 1)
        fail(path, QString("truncated: the PLY header declares data of at least %1 bytes, the file holds %2")
                       .arg(minBytes, 0, 'f', 0).arg(body, 0, 'f', 0));
}

/// assimp's structures as its importers left them, checked before anything
/// reads them: its own validation refuses point clouds (meshes without faces).
void checkStructure(const aiScene* scene, const QString& path) {
    if (scene->mNumMeshes > 0 && !scene->mMeshes) fail(path, "the file holds no mesh data");
    for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
        const aiMesh* mesh = scene->mMeshes[mi];
        if (!mesh || (mesh->mNumVertices > 0 && !mesh->mVertices) || (mesh->mNumFaces > 0 && !mesh->mFaces))
            fail(path, QString("mesh %1 is incomplete").arg(mi));
        for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
            const aiFace& face = mesh->mFaces[f];
            if (face.mNumIndices > 0 && !face.mIndices) fail(path, QString("face %1 of mesh %2 is incomplete").arg(f).arg(mi));
            for (unsigned c = 0; c < face.mNumIndices; ++c)
                if (face.mIndices[c] >= mesh->mNumVertices)
                    fail(path, QString("face %1 of mesh %2 uses vertex %3, but the mesh has %4")
                                   .arg(f).arg(mi).arg(face.mIndices[c]).arg(mesh->mNumVertices));
        }
    }
}

/// Polygons as triangle fans (only where assimp's triangulation did not run:
/// point clouds with a few faces).
void appendFaces(const aiMesh* mesh, int base, Mesh& out) {
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
        const aiFace& face = mesh->mFaces[f];
        for (unsigned c = 2; c < face.mNumIndices; ++c)   // points and lines give no triangles
            out.faces.push_back({base + int(face.mIndices[0]), base + int(face.mIndices[c - 1]), base + int(face.mIndices[c])});
    }
}

}  // namespace

namespace {

/// The file through assimp, in this process (see readIsolated).
Mesh readWithAssimp(const QString& path) {
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile(path.toStdString(), 0);
    if (!scene) fail(path, QString("cannot read mesh: ") + importer.GetErrorString());
    checkStructure(scene, path);
    bool allHaveFaces = scene->mNumMeshes > 0;
    for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) allHaveFaces = allHaveFaces && scene->mMeshes[mi]->mNumFaces > 0;
    if (allHaveFaces) {
        // assimp's validation and triangulation handle what it knows; they refuse point clouds
        scene = importer.ApplyPostProcessing(aiProcess_ValidateDataStructure | aiProcess_Triangulate | aiProcess_SortByPType);
        if (!scene) fail(path, QString("cannot read mesh: ") + importer.GetErrorString());
    }
    Mesh out;
    for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
        const aiMesh* mesh = scene->mMeshes[mi];
        const int base = int(out.vertices.size());
        if (out.vertices.size() + mesh->mNumVertices > std::size_t(std::numeric_limits<int>::max()))
            fail(path, "more vertices than Surfel can index");
        for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
            const aiVector3D& p = mesh->mVertices[v];
            const Vec3 x(p.x, p.y, p.z);
            if (!x.allFinite()) fail(path, QString("vertex %1 is not finite").arg(base + int(v)));
            if (x.cwiseAbs().maxCoeff() > kMaxCoordinate)
                fail(path, QString("vertex %1 lies too far from the origin (a coordinate beyond %2)").arg(base + int(v)).arg(kMaxCoordinate));
            out.vertices.push_back(x);
            if (mesh->HasVertexColors(0))
                out.colours.push_back(Eigen::Vector3f(mesh->mColors[0][v].r, mesh->mColors[0][v].g, mesh->mColors[0][v].b));
            if (mesh->HasNormals()) out.normals.push_back(Vec3(mesh->mNormals[v].x, mesh->mNormals[v].y, mesh->mNormals[v].z));
        }
        appendFaces(mesh, base, out);
    }
    if (out.normals.size() != out.vertices.size()) out.normals.clear();
    if (out.colours.size() != out.vertices.size()) out.colours.clear();
    return out;
}

// The child's answer on the pipe: a tag, then the error text or the arrays.
template <class T>
void put(std::string& out, const std::vector<T>& v) {
    const std::uint64_t n = v.size();
    out.append(reinterpret_cast<const char*>(&n), sizeof n);
    if (n) out.append(reinterpret_cast<const char*>(v.data()), n * sizeof(T));
}

template <class T>
bool take(const std::string& in, std::size_t& at, std::vector<T>& v) {
    std::uint64_t n = 0;
    if (in.size() - at < sizeof n) return false;
    std::memcpy(&n, in.data() + at, sizeof n);
    at += sizeof n;
    if (n > (in.size() - at) / sizeof(T)) return false;
    v.resize(n);
    if (n) std::memcpy(static_cast<void*>(v.data()), in.data() + at, n * sizeof(T));
    at += n * sizeof(T);
    return true;
}

void writeAll(int fd, const std::string& data) {
    for (std::size_t done = 0; done < data.size();) {
        const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
        if (n <= 0) return;
        done += std::size_t(n);
    }
}

/// Caps the child's address space at what it has plus half the machine's
/// memory, so that a
/// count in a damaged file makes assimp fail an allocation instead of
/// swapping the machine to a halt. Not under sanitizers: they reserve
/// terabytes of address space for their shadow memory.
void limitMemory() {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
    return;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
    return;
#endif
#endif
    const long pages = ::sysconf(_SC_PHYS_PAGES), pageSize = ::sysconf(_SC_PAGESIZE);
    if (pages <= 0 || pageSize <= 0) return;
    long used = 0;   // pages mapped now (a fork has all of its parent's)
    if (std::FILE* f = std::fopen("/proc/self/statm", "r")) {
        if (std::fscanf(f, "%ld", &used) != 1) used = 0;
        std::fclose(f);
    }
    const rlim_t limit = (rlim_t(used) + rlim_t(pages) / 2) * rlim_t(pageSize);
    const rlimit cap{limit, limit};
    ::setrlimit(RLIMIT_AS, &cap);
}

/// Reads the file with assimp in a forked child process. assimp 5.2 as
/// shipped aborts on failed internal assertions (a damaged 3MF archive
/// trips one in its zip reader), and some of its readers loop on malformed
/// input; neither may take the editor and the user's work with it. The
/// child sends the mesh back through a pipe; a child that dies or runs past
/// the time limit is reported as an error naming the file.
Mesh readIsolated(const QString& path) {
    int fds[2];
    if (::pipe(fds) != 0) fail(path, "cannot start the importer (no pipe)");
    const qint64 bytes = QFileInfo(path).size();
    const int timeoutMs = int(std::min<qint64>(600'000, 60'000 + bytes / 1000));   // 1 s per MB beyond a minute
    const pid_t child = ::fork();
    if (child < 0) {
        ::close(fds[0]);
        ::close(fds[1]);
        fail(path, "cannot start the importer (fork failed)");
    }
    if (child == 0) {
        ::close(fds[0]);
        // assimp's own complaints (assertion texts) would garble the caller's output
        const int null = ::open("/dev/null", O_WRONLY);
        if (null >= 0) ::dup2(null, 2);
        for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) ::signal(sig, SIG_DFL);
        limitMemory();
        std::string answer;
        try {
            const Mesh m = readWithAssimp(path);
            answer.push_back('M');
            put(answer, m.vertices);
            put(answer, m.normals);
            put(answer, m.colours);
            put(answer, m.faces);
        } catch (const std::exception& e) {
            answer = std::string("E") + e.what();
        }
        writeAll(fds[1], answer);
        ::_exit(0);
    }
    ::close(fds[1]);
    std::string answer;
    bool timedOut = false;
    QElapsedTimer clock;
    clock.start();
    for (char buffer[1 << 16];;) {
        pollfd pfd{fds[0], POLLIN, 0};
        const int left = timeoutMs - int(clock.elapsed());
        const int ready = left > 0 ? ::poll(&pfd, 1, left) : 0;
        if (ready < 0 && errno == EINTR) continue;
        if (ready <= 0) {
            timedOut = true;
            ::kill(child, SIGKILL);
            break;
        }
        const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        answer.append(buffer, std::size_t(n));
    }
    ::close(fds[0]);
    int status = 0;
    while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {}
    if (timedOut) fail(path, QString("the importer did not finish within %1 s; the file is damaged or too large").arg(timeoutMs / 1000));
    if (WIFSIGNALED(status) || answer.empty())
        fail(path, QString("the importer crashed on this file (assimp, signal %1); it is damaged or not a valid %2 file")
                       .arg(WIFSIGNALED(status) ? WTERMSIG(status) : 0).arg(QFileInfo(path).suffix().toUpper()));
    if (answer[0] == 'E') throw MeshError(answer.substr(1));
    Mesh m;
    std::size_t at = 1;
    if (answer[0] != 'M' || !take(answer, at, m.vertices) || !take(answer, at, m.normals) || !take(answer, at, m.colours) ||
        !take(answer, at, m.faces) || at != answer.size())
        fail(path, "the importer's answer was cut short");
    return m;
}

}  // namespace

Mesh importMesh(const QString& path) {
    if (!QFileInfo::exists(path)) fail(path, "no such file");
    if (QFileInfo(path).isDir()) fail(path, "is a folder, not a mesh file");
    checkPlyHeader(path);
    const Mesh out = readIsolated(path);
    if (out.vertices.empty()) fail(path, "the file holds no vertices");
    return weldVertices(out);
}

namespace {

Mesh readXyz(const QString& path) {
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly)) fail(path, f.exists() ? "cannot open: " + f.errorString() : "no such file");
    Mesh out;
    int line = 0;
    bool allNormals = true;
    while (!f.atEnd()) {
        ++line;
        const QByteArray text = f.readLine().trimmed();
        if (text.isEmpty() || text.startsWith('#')) continue;
        const QList<QByteArray> parts = text.simplified().split(' ');
        if (parts.size() != 3 && parts.size() != 6)
            fail(path, QString("line %1: expected 3 or 6 numbers, found %2").arg(line).arg(parts.size()));
        double v[6];
        for (int k = 0; k < int(parts.size()); ++k) {
            bool ok = false;
            v[k] = parts[k].toDouble(&ok);
            if (!ok || !std::isfinite(v[k])) fail(path, QString("line %1: '%2' is not a finite number").arg(line).arg(QString(parts[k])));
        }
        const Vec3 p(v[0], v[1], v[2]);
        if (p.cwiseAbs().maxCoeff() > kMaxCoordinate)
            fail(path, QString("line %1: the point lies too far from the origin (a coordinate beyond %2)").arg(line).arg(kMaxCoordinate));
        out.vertices.push_back(p);
        if (parts.size() == 6) out.normals.push_back(Vec3(v[3], v[4], v[5]));
        else allNormals = false;
    }
    if (!allNormals) out.normals.clear();
    if (out.vertices.empty()) fail(path, "the file holds no points");
    return out;
}

}  // namespace

Mesh importPoints(const QString& path) {
    if (path.endsWith(".xyz", Qt::CaseInsensitive) || path.endsWith(".txt", Qt::CaseInsensitive)) return readXyz(path);
    Mesh m = importMesh(path);
    m.faces.clear();
    return m;
}

Mesh importSolid(const QString& path) {
    Mesh m = importMesh(path);
    if (m.faces.empty()) fail(path, "a solid needs faces; this file holds only points");
    const TopologyReport t = analyze(m);
    if (t.nonManifoldEdges) fail(path, QString("not a solid: %1 edges have more than two faces").arg(t.nonManifoldEdges));
    if (t.boundaryEdges) fail(path, QString("not a closed solid: %1 boundary edges (holes)").arg(t.boundaryEdges));
    if (t.inconsistentEdges) fail(path, QString("not a solid: faces are wound inconsistently at %1 edges").arg(t.inconsistentEdges));
    return m;
}

}  // namespace surfel::model::io
