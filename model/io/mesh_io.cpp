// SPDX-License-Identifier: GPL-3.0-or-later
#include "mesh_io.h"
#include "point_readers.h"

#include "scene_file.h"

#include <Eigen/Geometry>
#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>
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
#include <optional>
#include <unordered_map>

namespace surfel::model::io {

namespace {

[[noreturn]] void fail(const QString& path, const QString& what) {
    throw MeshError((path + ": " + what).toStdString());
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

bool isPointTextPath(const QString& path) {
    const QString ext = QFileInfo(path).suffix().toLower();
    return ext == "xyz" || ext == "txt" || ext == "pwn" || ext == "xyzn" || ext == "xyzrgb";
}

bool isMeshPath(const QString& path) {
    const QString ext = QFileInfo(path).suffix().toLower();
    if (ext.isEmpty()) return false;
    if (isPointTextPath(path)) return true;
    return Assimp::Importer().IsExtensionSupported(("." + ext).toStdString());
}

namespace {

/// Refuses a file whose first bytes cannot begin its extension's format,
/// before assimp reads all of it: a sparse or zero-filled file of gigabytes
/// is named at once. Text formats hold no NUL byte; glTF binary, 3MF (a zip)
/// and PLY begin with their magic. Binary STL may begin with anything.
void checkSignature(const QString& path, const QByteArray& head) {
    const QString ext = QFileInfo(path).suffix().toLower();
    const int nul = int(head.left(1 << 16).indexOf('\0'));
    if ((ext == "obj" || ext == "off" || ext == "dae" || ext == "gltf") && nul >= 0)
        fail(path, QString("binary data (a NUL byte at byte %1) in a text format: not a valid %2 file").arg(nul).arg(ext.toUpper()));
    if (ext == "glb" && !head.startsWith("glTF")) fail(path, "not a binary glTF file (it does not begin with 'glTF')");
    if (ext == "3mf" && !head.startsWith("PK")) fail(path, "not a 3MF file (a 3MF file is a zip archive; this one does not begin with 'PK')");
    if (ext == "ply" && !head.isEmpty() && !head.left(3).toLower().startsWith("ply")) fail(path, "the first line is not 'ply'");
}

/// Checks a PLY header before assimp sees the file. assimp 5.2 loops forever
/// on a header without end_header, allocates whatever count a header
/// declares, and silently returns the vertices present when a file holds
/// fewer than declared; each is a clear error here instead.
void checkPlyHeader(const QString& path) {
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly)) fail(path, "cannot open: " + f.errorString());
    const QByteArray head = f.read(1 << 20);
    checkSignature(path, head);
    // assimp takes "PLY" in any case as PLY (and loops on what follows "pLy")
    if (!head.left(3).toLower().startsWith("ply")) return;   // not PLY after all: assimp decides
    f.seek(0);
    const points::PlyHeader h = points::readPlyHeader(f, path);
    // the least the body can hold for the declared counts: a scalar takes its
    // size in binary and at least two characters ("0 ") in ASCII, a list at least its count
    double minBytes = 0;
    for (const points::PlyElement& e : h.elements) {
        double bytes = 0;
        for (const points::PlyProperty& p : e.properties)
            bytes += h.format == points::PlyHeader::Ascii ? 2 : points::plyTypeSize(p.list ? p.countType : p.type);
        minBytes += double(e.count) * bytes;
    }
    const double body = double(f.size()) - double(h.bodyStart);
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
        resetSignalCleanup();   // the parent's staging files are not the child's to remove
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
    try {
        // the importer's child may take half the memory (limitMemory); a file
        // larger than that cannot be a mesh it could read
        checkInput(path, physicalMemory() / 2, "mesh");
    } catch (const FileError& e) {
        throw MeshError(e.what());
    }
    checkPlyHeader(path);
    // a PLY point cloud is read here: assimp 5.2 skips a line feed that
    // begins a binary body as the header's line end and reads every value a
    // byte off (CGAL's oni.ply: "vertex 0 is not finite")
    if (QFileInfo(path).suffix().toLower() == "ply")
        if (std::optional<Mesh> cloud = points::readPly(path, true)) return weldVertices(*cloud);
    const Mesh out = readIsolated(path);
    if (out.vertices.empty()) fail(path, "the file holds no vertices");
    return weldVertices(out);
}

QString pointColumns(const Mesh& points) {
    QString c = "x y z";
    if (!points.normals.empty()) c += " nx ny nz";
    if (!points.colours.empty()) c += " r g b";
    return c;
}

Mesh importPoints(const QString& path) {
    if (isPointTextPath(path)) return points::readText(path);
    const QString ext = QFileInfo(path).suffix().toLower();
    if (ext == "off")
        if (std::optional<Mesh> m = points::readOff(path)) return std::move(*m);
    if (ext == "ply")
        if (std::optional<Mesh> m = points::readPly(path)) return std::move(*m);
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
