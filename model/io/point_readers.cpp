// SPDX-License-Identifier: GPL-3.0-or-later
#include "point_readers.h"

#include "safe_file.h"
#include "scene_file.h"

#include <QFile>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace surfel::model::io::points {

namespace {

[[noreturn]] void fail(const QString& path, const QString& what) {
    throw MeshError((path + ": " + what).toStdString());
}

/// Opens a point set for reading after checking what the path names (a
/// regular file small enough: a point takes 48 bytes here, position and
/// normal, and at least 6 in a file, "0 0 0\n").
void openPointSet(QFile& f, const QString& path) {
    try {
        checkInput(path, physicalMemory() / 16, "point set");
    } catch (const FileError& e) {
        throw MeshError(e.what());
    }
    f.setFileName(path);
    if (!f.open(QIODevice::ReadOnly)) fail(path, "cannot open: " + f.errorString());
}

/// The first `count` words as finite numbers; `where` names the line.
void readNumbers(const QList<QByteArray>& words, int count, double* v, const QString& where, const QString& path) {
    for (int k = 0; k < count; ++k) {
        bool ok = false;
        v[k] = words[k].toDouble(&ok);
        if (!ok || !std::isfinite(v[k])) fail(path, QString("%1: '%2' is not a finite number").arg(where, QString(words[k])));
    }
}

/// x y z as a point, refused beyond kMaxCoordinate.
Vec3 checkedPoint(const double* v, const QString& where, const QString& path) {
    const Vec3 p(v[0], v[1], v[2]);
    if (!p.allFinite()) fail(path, where + " is not finite");
    if (p.cwiseAbs().maxCoeff() > kMaxCoordinate)
        fail(path, QString("%1: the point lies too far from the origin (a coordinate beyond %2)").arg(where).arg(kMaxCoordinate));
    return p;
}

/// Three columns after x y z are colours, not normals, when they are all
/// integers in 0..255 beyond 1 somewhere (r g b as bytes), or all in 0..1
/// and not of unit length (r g b as fractions). Normals of unit length in
/// 0..1 (a surface facing one octant) stay normals.
bool looksLikeColours(const std::vector<Vec3>& c) {
    bool bytes = true, fractions = true, units = true, aboveOne = false;
    for (const Vec3& v : c) {
        for (int d = 0; d < 3; ++d) {
            bytes = bytes && v[d] >= 0 && v[d] <= 255 && v[d] == std::floor(v[d]);
            fractions = fractions && v[d] >= 0 && v[d] <= 1;
            aboveOne = aboveOne || v[d] > 1;
        }
        units = units && std::abs(v.norm() - 1) < 0.05;
    }
    return (bytes && aboveOne) || (fractions && !units);
}

std::vector<Eigen::Vector3f> asColours(const std::vector<Vec3>& c) {
    double top = 0;
    for (const Vec3& v : c) top = std::max(top, v.maxCoeff());
    const double scale = top > 1 ? 1.0 / 255 : 1.0;
    std::vector<Eigen::Vector3f> out;
    out.reserve(c.size());
    for (const Vec3& v : c) out.push_back((v * scale).cwiseMax(0.0).cwiseMin(1.0).cast<float>());
    return out;
}

/// XYZ text is read a line at a time, and a line is at most this long: a
/// file without line breaks (a sparse or binary file) is refused at once
/// instead of being read whole as one line.
constexpr qint64 kMaxXyzLine = 4096;

/// The next line of an OFF file that holds something (comments and blank
/// lines skipped), split into words; empty at the end.
QList<QByteArray> offLine(QFile& f, int& line, const QString& path) {
    while (!f.atEnd()) {
        ++line;
        QByteArray text = f.readLine(kMaxXyzLine + 1);
        if (!text.endsWith('\n') && !f.atEnd())
            fail(path, QString("line %1 is longer than %2 characters: not OFF text").arg(line).arg(kMaxXyzLine));
        const int hash = text.indexOf('#');
        if (hash >= 0) text.truncate(hash);
        text = text.simplified();
        if (!text.isEmpty()) return text.split(' ');
    }
    return {};
}

/// A binary scalar of `type` at `at`, in the file's byte order.
double plyValue(const char* at, const QByteArray& type, bool bigEndian) {
    char b[8];
    const int n = plyTypeSize(type);
    static_assert(std::endian::native == std::endian::little, "the readers assume a little-endian host");
    for (int i = 0; i < n; ++i) b[i] = at[bigEndian ? n - 1 - i : i];
    const auto as = [&b]<typename T>(T) {
        T v;
        std::memcpy(&v, b, sizeof v);
        return double(v);
    };
    if (type == "char" || type == "int8") return as(std::int8_t{});
    if (type == "uchar" || type == "uint8") return as(std::uint8_t{});
    if (type == "short" || type == "int16") return as(std::int16_t{});
    if (type == "ushort" || type == "uint16") return as(std::uint16_t{});
    if (type == "int" || type == "int32") return as(std::int32_t{});
    if (type == "uint" || type == "uint32") return as(std::uint32_t{});
    if (type == "float" || type == "float32") return as(float{});
    return as(double{});
}

/// Skips one record of an element holding lists, in a binary body.
void skipBinaryRecord(QFile& f, const PlyElement& e, bool bigEndian, const QString& path) {
    for (const PlyProperty& p : e.properties) {
        qint64 bytes = plyTypeSize(p.type);
        if (p.list) {
            const QByteArray count = f.read(plyTypeSize(p.countType));
            if (count.size() < plyTypeSize(p.countType)) fail(path, "truncated: the file ends inside element '" + QString(e.name) + "'");
            bytes *= qint64(plyValue(count.constData(), p.countType, bigEndian));
        }
        if (bytes < 0 || !f.seek(f.pos() + bytes) || f.pos() > f.size())
            fail(path, "truncated: the file ends inside element '" + QString(e.name) + "'");
    }
}

/// Moves past the elements before the vertices.
void skipElements(QFile& f, const PlyHeader& h, const PlyElement& until, const QString& path) {
    for (const PlyElement& e : h.elements) {
        if (&e == &until) return;
        const bool lists = std::any_of(e.properties.begin(), e.properties.end(), [](const PlyProperty& p) { return p.list; });
        for (qint64 r = 0; r < e.count; ++r) {
            if (h.format == PlyHeader::Ascii) {
                const QByteArray record = f.readLine(kMaxXyzLine + 1);   // an ASCII record is a line
                if (record.isEmpty()) fail(path, "truncated: the file ends inside element '" + QString(e.name) + "'");
                if (!record.endsWith('\n') && !f.atEnd())
                    fail(path, QString("a line of element '%1' is longer than %2 characters").arg(QString(e.name)).arg(kMaxXyzLine));
            } else if (lists) {
                skipBinaryRecord(f, e, h.format == PlyHeader::BigEndian, path);
            } else {
                qint64 bytes = 0;
                for (const PlyProperty& p : e.properties) bytes += plyTypeSize(p.type);
                // in doubles first: a damaged count times the record may pass any integer's range
                if (double(bytes) * double(e.count - r) > double(f.size() - f.pos()) || !f.seek(f.pos() + bytes * (e.count - r)))
                    fail(path, "truncated: the file ends inside element '" + QString(e.name) + "'");
                break;
            }
        }
    }
}

}  // namespace

int plyTypeSize(const QByteArray& t) {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
    if (t == "double" || t == "float64") return 8;
    return 0;
}

PlyHeader readPlyHeader(QFile& f, const QString& path) {
    if (f.size() == 0) fail(path, "the file is empty");
    PlyHeader h;
    bool haveFormat = false;
    for (int line = 1;; ++line) {
        if (f.atEnd() || f.pos() > (1 << 20)) fail(path, "the PLY header has no end_header line (truncated or not PLY)");
        const QByteArray raw = f.readLine(kMaxXyzLine + 1).trimmed();
        const QList<QByteArray> w = raw.simplified().split(' ');
        if (line == 1) {
            if (raw != "ply") fail(path, "the first line is not 'ply'");
        } else if (w[0] == "end_header") {
            break;
        } else if (w[0] == "format") {
            if (w.size() < 3) fail(path, "the PLY format line is incomplete");
            if (w[1] == "ascii") h.format = PlyHeader::Ascii;
            else if (w[1] == "binary_little_endian") h.format = PlyHeader::LittleEndian;
            else if (w[1] == "binary_big_endian") h.format = PlyHeader::BigEndian;
            else fail(path, "unknown PLY format '" + QString(w[1]) + "'");
            if (w[2] != "1.0") fail(path, "unsupported PLY version " + QString(w[2]) + " (only 1.0 exists)");
            haveFormat = true;
        } else if (w[0] == "element") {
            bool ok = w.size() == 3;
            const qint64 count = ok ? w[2].toLongLong(&ok) : 0;
            if (!ok || count < 0) fail(path, QString("PLY header line %1: the element has no valid count").arg(line));
            h.elements.push_back({w[1], count, {}});
        } else if (w[0] == "property") {
            if (h.elements.empty()) fail(path, QString("PLY header line %1: a property before any element").arg(line));
            PlyProperty p;
            p.list = w.size() == 5 && w[1] == "list";
            if (p.list) p.countType = w[2];
            p.type = p.list ? w[3] : w.size() == 3 ? w[1] : QByteArray();
            p.name = w.back();
            if (plyTypeSize(p.type) == 0 || (p.list && plyTypeSize(p.countType) == 0))
                fail(path, QString("PLY header line %1: a property of unknown type").arg(line));
            h.elements.back().properties.push_back(p);
        } else if (w[0] != "comment" && w[0] != "obj_info" && !raw.isEmpty()) {
            fail(path, QString("PLY header line %1 is not a PLY header line").arg(line));
        }
    }
    if (!haveFormat) fail(path, "the PLY header has no format line");
    h.bodyStart = f.pos();
    return h;
}

Mesh readText(const QString& path) {
    QFile f;
    openPointSet(f, path);
    Mesh out;
    std::vector<Vec3> extra[2];   // columns 4-6 and 7-9, read as they are and named once all are seen
    int line = 0, columns = 0;
    bool sameColumns = true;
    while (!f.atEnd()) {
        ++line;
        QByteArray text = f.readLine(kMaxXyzLine + 1);
        if (!text.endsWith('\n') && !f.atEnd())
            fail(path, QString("line %1 is longer than %2 characters: not XYZ text").arg(line).arg(kMaxXyzLine));
        if (text.contains('\0')) fail(path, QString("line %1 holds binary data (a NUL byte): not XYZ text").arg(line));
        if (line == 1 && text.startsWith("\xEF\xBB\xBF")) text.remove(0, 3);   // a UTF-8 byte order mark
        text = text.trimmed();
        if (text.isEmpty() || text.startsWith('#')) continue;
        const QList<QByteArray> parts = text.simplified().split(' ');
        if (parts.size() != 3 && parts.size() != 6 && parts.size() != 9)
            fail(path, QString("line %1: expected 3, 6 or 9 numbers (x y z, then normals or colours), found %2").arg(line).arg(parts.size()));
        double v[9];
        const QString where = QString("line %1").arg(line);
        readNumbers(parts, int(parts.size()), v, where, path);
        out.vertices.push_back(checkedPoint(v, where, path));
        if (columns == 0) columns = int(parts.size());
        sameColumns = sameColumns && columns == int(parts.size());
        for (int g = 0; g < 2 && sameColumns; ++g)
            if (parts.size() >= 6 + 3 * g) extra[g].push_back(Vec3(v[3 + 3 * g], v[4 + 3 * g], v[5 + 3 * g]));
    }
    // lines that disagree on their columns give positions only, and so do
    // columns that are zero throughout (placeholders some tools write for normals)
    for (std::vector<Vec3>& e : extra)
        if (std::all_of(e.begin(), e.end(), [](const Vec3& v) { return v.isZero(0); })) e.clear();
    if (sameColumns && columns == 9) {
        out.normals = extra[0];
        out.colours = asColours(extra[1]);
    } else if (sameColumns && columns == 6 && !extra[0].empty()) {
        if (looksLikeColours(extra[0])) out.colours = asColours(extra[0]);
        else out.normals = extra[0];
    }
    if (out.vertices.empty()) fail(path, "the file holds no points");
    return out;
}

/// The vertices (and, in NOFF, normals) of an OFF file; nullopt for what
/// this does not read (binary OFF, colours, other dimensions), which assimp
/// then tries.
std::optional<Mesh> readOff(const QString& path) {
    QFile f;
    openPointSet(f, path);
    int line = 0;
    QList<QByteArray> words = offLine(f, line, path);
    if (words.isEmpty() || (words[0] != "OFF" && words[0] != "NOFF")) return std::nullopt;
    const bool normals = words[0] == "NOFF";
    words.removeFirst();   // the counts may follow the keyword on its line
    if (words.isEmpty()) words = offLine(f, line, path);
    bool ok = words.size() >= 2;
    const qint64 count = ok ? words[0].toLongLong(&ok) : 0;
    if (!ok || count < 0) fail(path, QString("line %1: expected the vertex, face and edge counts").arg(line));
    // a vertex takes at least 6 bytes ("0 0 0\n"): a count the file cannot hold is damage, not a reason to allocate
    if (count > f.size() / 6 + 1) fail(path, QString("line %1: %2 vertices cannot fit in a file of %3 bytes").arg(line).arg(count).arg(f.size()));
    Mesh out;
    out.vertices.reserve(std::size_t(count));
    const int columns = normals ? 6 : 3;
    for (qint64 i = 0; i < count; ++i) {
        words = offLine(f, line, path);
        if (words.isEmpty()) fail(path, QString("the file ends after %1 of its %2 vertices").arg(i).arg(count));
        if (words.size() < columns) fail(path, QString("line %1: expected %2 numbers for a vertex, found %3").arg(line).arg(columns).arg(words.size()));
        double v[6];
        const QString where = QString("line %1").arg(line);
        readNumbers(words, columns, v, where, path);
        out.vertices.push_back(checkedPoint(v, where, path));
        if (normals) out.normals.push_back(Vec3(v[3], v[4], v[5]));
    }
    if (out.vertices.empty()) fail(path, "the file holds no points");
    return out;
}


std::optional<Mesh> readPly(const QString& path, bool cloudsOnly) {
    QFile f;
    openPointSet(f, path);
    const PlyHeader h = readPlyHeader(f, path);
    const auto vertex = std::find_if(h.elements.begin(), h.elements.end(), [](const PlyElement& e) { return e.name == "vertex"; });
    if (vertex == h.elements.end()) fail(path, "the PLY file has no vertex element");
    if (cloudsOnly && std::any_of(h.elements.begin(), h.elements.end(), [](const PlyElement& e) { return e.name == "face" && e.count > 0; }))
        return std::nullopt;
    // where each wanted property sits in a vertex record
    const char* const wanted[] = {"x", "y", "z", "nx", "ny", "nz", "red", "green", "blue"};
    int slot[9], offset[9];
    std::fill(slot, slot + 9, -1);
    int recordBytes = 0;
    for (int k = 0; k < int(vertex->properties.size()); ++k) {
        const PlyProperty& p = vertex->properties[std::size_t(k)];
        if (p.list) return std::nullopt;
        for (int w = 0; w < 9; ++w)
            if (p.name == wanted[w]) slot[w] = k, offset[w] = recordBytes;
        recordBytes += plyTypeSize(p.type);
    }
    if (slot[0] < 0 || slot[1] < 0 || slot[2] < 0) fail(path, "the PLY vertices have no x, y and z");
    const bool hasNormals = slot[3] >= 0 && slot[4] >= 0 && slot[5] >= 0;
    const bool hasColours = slot[6] >= 0 && slot[7] >= 0 && slot[8] >= 0;
    // in doubles: a damaged count times the record's bytes may pass any integer's range
    const double least = double(vertex->count) * (h.format == PlyHeader::Ascii ? 2.0 * double(vertex->properties.size()) : recordBytes);
    if (least > double(f.size() - h.bodyStart))
        fail(path, QString("truncated: the PLY header declares %1 vertices, which need at least %2 bytes; the file holds %3")
                       .arg(vertex->count).arg(least, 0, 'f', 0).arg(f.size() - h.bodyStart));
    skipElements(f, h, *vertex, path);
    Mesh out;
    out.vertices.reserve(std::size_t(vertex->count));
    std::vector<Vec3> normals, colours;
    const bool big = h.format == PlyHeader::BigEndian;
    double v[9] = {};
    for (qint64 i = 0; i < vertex->count; ++i) {
        if (h.format == PlyHeader::Ascii) {
            const QByteArray text = f.readLine(kMaxXyzLine + 1);
            if (!text.endsWith('\n') && !f.atEnd())
                fail(path, QString("vertex %1: the line is longer than %2 characters").arg(i).arg(kMaxXyzLine));
            const QList<QByteArray> words = text.simplified().split(' ');
            if (words.size() < int(vertex->properties.size()))
                fail(path, QString("vertex %1: expected %2 numbers, found %3 (truncated?)").arg(i).arg(vertex->properties.size()).arg(words.size()));
            for (int w = 0; w < 9; ++w) {
                if (slot[w] < 0) continue;
                bool ok = false;
                v[w] = words[slot[w]].toDouble(&ok);
                if (!ok) fail(path, QString("vertex %1: '%2' is not a number").arg(i).arg(QString(words[slot[w]])));
            }
        } else {
            const QByteArray record = f.read(recordBytes);
            if (record.size() < recordBytes) fail(path, QString("truncated: the file ends at vertex %1 of %2").arg(i).arg(vertex->count));
            for (int w = 0; w < 9; ++w)
                if (slot[w] >= 0) v[w] = plyValue(record.constData() + offset[w], vertex->properties[std::size_t(slot[w])].type, big);
        }
        out.vertices.push_back(checkedPoint(v, QString("vertex %1").arg(i), path));
        if (hasNormals) normals.push_back(Vec3(v[3], v[4], v[5]));
        if (hasColours) colours.push_back(Vec3(v[6], v[7], v[8]));
    }
    if (out.vertices.empty()) fail(path, "the file holds no points");
    const bool placeholders = std::all_of(normals.begin(), normals.end(), [](const Vec3& n) { return n.isZero(0); });
    if (hasNormals && !placeholders && std::all_of(normals.begin(), normals.end(), [](const Vec3& n) { return n.allFinite(); }))
        out.normals = std::move(normals);
    if (hasColours) {
        // bytes by their type, fractions as floats
        const bool bytes = plyTypeSize(vertex->properties[std::size_t(slot[6])].type) == 1;
        out.colours.reserve(colours.size());
        for (const Vec3& c : colours) out.colours.push_back((bytes ? c / 255 : c).cwiseMax(0.0).cwiseMin(1.0).cast<float>());
    }
    return out;
}

}  // namespace surfel::model::io::points
