// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Files in and out that never lose the user's work.
///
/// Writes are staged beside their target, checked (every write's result,
/// the size on disk, fsync) and renamed over it only when whole, so the old
/// file survives a full disk, a crash or a kill. What is at the path is
/// respected: a symlink is written through, a read-only file or anything that
/// is not a regular file is refused, a replaced file keeps its permissions.
/// Reads refuse what is not a regular file and anything larger than a limit
/// set from the machine's memory. Every error is one line naming the path the
/// user gave and the reason.

#include <QByteArray>
#include <QString>
#include <cstddef>
#include <memory>
#include <stdexcept>
#include <vector>

namespace surfel::model::io {

/// A file that cannot be read or written; what() names the user's path.
class FileError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// Checks, before any work, that `path` can be written, and returns the file
/// that a write replaces (a symlink's final target). Refuses a missing or
/// unwritable folder, a folder, FIFO, device or socket at the path, and a
/// read-only file (even for root, who could write it).
QString checkOutput(const QString& path);

/// Checks that `path` is a regular file of at most `maxBytes` and returns its
/// size. `what` names the kind of file in the message ("scene", "point set").
qint64 checkInput(const QString& path, qint64 maxBytes, const char* what);

/// The whole of a checked input file (see checkInput).
QByteArray readBounded(const QString& path, qint64 maxBytes, const char* what);

/// Physical memory of this machine in bytes (8 GiB when unknown): readers
/// bound what they take by it.
qint64 physicalMemory();

/// One file being written beside its final place.
class StagedFile {
public:
    /// Appends; a failure is remembered and reported by StagedWrite::commit.
    bool write(const void* data, std::size_t bytes);
    bool write(const QByteArray& b) { return write(b.constData(), std::size_t(b.size())); }
    bool seek(qint64 offset);
    qint64 position() const { return m_position; }
    qint64 extent() const { return m_extent; }
    /// The staging file, for writers that open it by name (see external).
    const QString& tempPath() const { return m_temp; }
    /// Written by a library through tempPath() rather than through write():
    /// its size cannot be checked against what was meant, so the caller
    /// verifies the content (a zip's end record, for 3MF).
    bool external = false;

private:
    friend class StagedWrite;
    QString m_final, m_temp;
    int m_fd = -1;
    int m_slot = -1;          ///< entry in the signal handler's list of files to remove
    bool m_placed = false;    ///< renamed into place: nothing left to remove
    int m_error = 0;          ///< errno of the first failed write
    qint64 m_position = 0, m_extent = 0;
};

/// A write of one file and its side files (glTF's .bin), renamed into place
/// together after every one of them is whole.
class StagedWrite {
public:
    /// Checks the path (checkOutput) and sweeps staging files left beside it
    /// by processes that were killed.
    explicit StagedWrite(const QString& userPath);
    ~StagedWrite();   // removes whatever was not committed
    StagedWrite(const StagedWrite&) = delete;
    StagedWrite& operator=(const StagedWrite&) = delete;

    /// The file that replaces the target (the symlink's target for a link).
    const QString& target() const { return m_target; }
    /// A staging file for `finalPath`: the target or a file beside it.
    StagedFile& stage(const QString& finalPath);
    /// The reason the first failed write failed ("no space left on device"), or empty.
    QString writeError() const;
    /// The file staged for `path` (its final path or its staging file), or nullptr.
    StagedFile* staged(const QString& path);
    /// fsyncs and checks every staged file, keeps the permissions of the
    /// files replaced and renames them into place; throws FileError naming
    /// the user's path, leaving every old file as it was.
    void commit();

private:
    [[noreturn]] void fail(const QString& why) const;
    void verify(StagedFile& f) const;
    QString m_user, m_target;
    std::vector<std::unique_ptr<StagedFile>> m_files;
};

/// `data` as the whole content of `path`, staged and renamed (see StagedWrite).
void writeFileAtomically(const QString& path, const QByteArray& data);

/// On SIGINT, SIGTERM and SIGHUP, staging files are removed before the
/// process ends as the signal would end it; SIGXFSZ (a file size limit) is
/// ignored so the write fails with a reason instead of killing the process.
void installSignalCleanup();
/// The default actions again (a forked child that stages nothing).
void resetSignalCleanup();

}  // namespace surfel::model::io
