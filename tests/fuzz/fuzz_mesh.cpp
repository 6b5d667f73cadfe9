// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target: every point and mesh importer. The first byte picks the
// format (the file's extension, which selects the reader), the rest is the
// file. Any input must import or throw MeshError naming the file; what
// imports must be finite and indexed in range.
// Our own code runs in this process, so that any crash in it surfaces: the
// XYZ reader, the PLY header check, the pipe and the checks after it. assimp
// runs in the child process the product uses: assimp 5.2's readers abort on
// a damaged 3MF archive (tests/data/bad/damaged-crc.3mf) and allocate
// gigabytes for counts in a COLLADA file, which is assimp's to fix; what is
// tested there is that the caller survives all of it with a clear error.
#include "model/io/mesh_io.h"

#include <QByteArray>
#include <QFile>
#include <QString>
#include <cstdint>
#include <cstdlib>
#include <iterator>
#include <unistd.h>

using namespace surfel::model;

namespace {

const char* const kExtensions[] = {"ply", "obj", "stl", "xyz", "gltf", "glb", "off", "dae", "3mf", "fbx"};

/// One scratch folder per fuzzing process.
const QString& scratch() {
    static const QString dir = [] {
        char tmpl[] = "/tmp/surfel-fuzz-XXXXXX";
        const char* made = mkdtemp(tmpl);
        if (!made) std::abort();
        return QString::fromLocal8Bit(made);
    }();
    return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 1) return 0;
    const QString ext = kExtensions[data[0] % std::size(kExtensions)];
    const QString path = scratch() + "/input." + ext;
    {
        QFile f(path);
        if (!f.open(QIODevice::WriteOnly | QIODevice::Truncate)) std::abort();
        f.write(reinterpret_cast<const char*>(data + 1), qsizetype(size - 1));
    }
    for (int reader = 0; reader < 2; ++reader) {
        try {
            const Mesh m = reader == 0 ? io::importPoints(path) : io::importMesh(path);
            if (m.vertices.empty()) std::abort();   // an empty result must be an error
            for (const Vec3& v : m.vertices)
                if (!v.allFinite()) std::abort();
            for (const Face& f : m.faces)
                for (int c = 0; c < 3; ++c)
                    if (f[c] < 0 || f[c] >= int(m.vertices.size())) std::abort();
        } catch (const io::MeshError& e) {
            if (!QString(e.what()).startsWith(path + ": ")) std::abort();   // errors name the file
        }
    }
    return 0;
}
