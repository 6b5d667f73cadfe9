// SPDX-License-Identifier: GPL-3.0-or-later
#include "safe_file.h"

#include <QDateTime>
#include <QDir>
#include <QFileInfo>
#include <atomic>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

// QSaveFile would stage and rename too, but it neither checks that every
// byte reached the disk (it trusts write(2) and close), nor writes through a
// symlink, nor refuses a read-only target for root, nor can it stage side
// files written by a library (assimp's glTF .bin) so they land together.

namespace surfel::model::io {

namespace {

[[noreturn]] void fail(const QString& path, const QString& why) { throw FileError((path + ": " + why).toStdString()); }

/// strerror in the lower case of a message that goes on.
QString reason(int err) {
    QString s = QString::fromLocal8Bit(std::strerror(err));
    if (!s.isEmpty()) s[0] = s[0].toLower();
    return s;
}

QString mib(qint64 bytes) { return QString::number(double(bytes) / (1 << 20), 'f', 1) + " MiB"; }

QByteArray local(const QString& p) { return QFile::encodeName(p); }

/// What is at `st` when it is not a regular file, for "PATH is ...".
QString notRegular(const struct stat& st) {
    if (S_ISDIR(st.st_mode)) return "is a folder";
    if (S_ISFIFO(st.st_mode)) return "is a named pipe (FIFO)";
    if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode)) return "is a device";
    if (S_ISSOCK(st.st_mode)) return "is a socket";
    return "is not a regular file";
}

// ---- staging files removed on a signal ----------------------------------
// The handler may only touch memory that needs no locks: fixed slots, each
// free (0), being filled (1) or naming a staging file (2).
constexpr int kSlots = 64;
char g_paths[kSlots][PATH_MAX];
std::atomic<int> g_state[kSlots];

int claimSlot(const QByteArray& path) {
    if (path.size() >= PATH_MAX) return -1;
    for (int i = 0; i < kSlots; ++i) {
        int expected = 0;
        if (!g_state[i].compare_exchange_strong(expected, 1)) continue;
        std::memcpy(g_paths[i], path.constData(), std::size_t(path.size()) + 1);
        g_state[i].store(2);
        return i;
    }
    return -1;   // more staging files at once than slots: they are swept on the next run
}

void releaseSlot(int& slot) {
    if (slot >= 0) g_state[slot].store(0);
    slot = -1;
}

extern "C" void removeStagedAndDie(int sig) {
    for (int i = 0; i < kSlots; ++i)
        if (g_state[i].load() == 2) ::unlink(g_paths[i]);
    ::signal(sig, SIG_DFL);
    ::raise(sig);
}

/// Follows symlinks from `abs` to the file a write replaces (which need not exist).
QString resolveLinks(const QString& userPath, QString abs) {
    for (int hop = 0; hop < 40; ++hop) {
        struct stat st {};
        if (::lstat(local(abs).constData(), &st) != 0) {
            if (errno == ENOENT) return abs;
            fail(userPath, reason(errno));
        }
        if (!S_ISLNK(st.st_mode)) return abs;
        const QString link = QFileInfo(abs).symLinkTarget();   // absolute, resolved against the link's folder
        if (link.isEmpty()) fail(userPath, "cannot read the symbolic link");
        abs = link;
    }
    fail(userPath, "too many levels of symbolic links");
}

/// Staging files are ".NAME.surfel-tmp-PID-N": the pid tells the sweep
/// whether the process that wrote one is gone.
const QString kTempTag = ".surfel-tmp-";

void sweep(const QString& dir) {
    const QDir d(dir);
    for (const QString& name : d.entryList({"." + QString("*") + kTempTag + "*"}, QDir::Files | QDir::Hidden | QDir::System)) {
        const QString rest = name.mid(name.lastIndexOf(kTempTag) + kTempTag.size());
        bool ok = false;
        const long pid = rest.section('-', 0, 0).toLong(&ok);
        if (!ok || pid <= 0 || pid == long(::getpid())) continue;
        if (::kill(pid_t(pid), 0) != 0 && errno == ESRCH) ::unlink(local(d.filePath(name)).constData());
    }
    // folders staged by earlier versions of Surfel, left by a killed export
    const QDateTime hourAgo = QDateTime::currentDateTime().addSecs(-3600);
    for (const QFileInfo& f : d.entryInfoList({".surfel-export-*"}, QDir::Dirs | QDir::Hidden | QDir::NoDotAndDotDot))
        if (f.lastModified() < hourAgo) QDir(f.filePath()).removeRecursively();
}

}  // namespace

QString checkOutput(const QString& path) {
    if (path.isEmpty()) throw FileError("no output file name given");
    const QString target = resolveLinks(path, QFileInfo(path).absoluteFilePath());
    struct stat st {};
    if (::stat(local(target).constData(), &st) == 0) {
        if (!S_ISREG(st.st_mode)) fail(path, notRegular(st) + ", not a file that can be replaced");
        if ((st.st_mode & 0222) == 0)
            fail(path, QString("is read-only (mode %1); make it writable or choose another name").arg(st.st_mode & 07777, 4, 8, QChar('0')));
        if (::access(local(target).constData(), W_OK) != 0) fail(path, "cannot write: " + reason(errno));
    } else if (errno != ENOENT) {
        fail(path, reason(errno));
    }
    const QString dir = QFileInfo(target).absolutePath();
    struct stat ds {};
    if (::stat(local(dir).constData(), &ds) != 0) fail(path, "the folder " + dir + " does not exist");
    if (!S_ISDIR(ds.st_mode)) fail(path, dir + " is not a folder");
    if (::access(local(dir).constData(), W_OK | X_OK) != 0) fail(path, "cannot create files in " + dir + ": " + reason(errno));
    return target;
}

qint64 physicalMemory() {
    const long pages = ::sysconf(_SC_PHYS_PAGES), size = ::sysconf(_SC_PAGESIZE);
    return pages > 0 && size > 0 ? qint64(pages) * size : qint64(8) << 30;
}

qint64 checkInput(const QString& path, qint64 maxBytes, const char* what) {
    struct stat st {};
    if (::stat(local(path).constData(), &st) != 0) fail(path, errno == ENOENT ? QString("no such file") : reason(errno));
    if (!S_ISREG(st.st_mode)) fail(path, notRegular(st) + QString(", not a %1 file").arg(what));
    if (st.st_size > maxBytes)
        fail(path, QString("is %1, more than the %2 a %3 file may have on this machine (a share of its memory)")
                       .arg(mib(st.st_size), mib(maxBytes), what));
    if (::access(local(path).constData(), R_OK) != 0) fail(path, "cannot read: " + reason(errno));
    return qint64(st.st_size);
}

QByteArray readBounded(const QString& path, qint64 maxBytes, const char* what) {
    const qint64 size = checkInput(path, maxBytes, what);
    const int fd = ::open(local(path).constData(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) fail(path, "cannot open: " + reason(errno));
    QByteArray data;
    data.resize(qsizetype(std::min(size, maxBytes) + 1));   // one more: a file that grew past the limit shows it
    qint64 got = 0;
    while (got < qint64(data.size())) {
        const ssize_t n = ::read(fd, data.data() + got, std::size_t(data.size() - got));
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) {
            const int err = errno;
            ::close(fd);
            fail(path, "cannot read: " + reason(err));
        }
        if (n == 0) break;
        got += n;
        if (got == qint64(data.size()) && got <= maxBytes) data.resize(qsizetype(std::min(maxBytes + 1, 2 * got)));
    }
    ::close(fd);
    if (got > maxBytes) fail(path, QString("grew past the %1 a %2 file may have while it was read").arg(mib(maxBytes), what));
    data.resize(qsizetype(got));
    return data;
}

// ---- staged writes -------------------------------------------------------

bool StagedFile::write(const void* data, std::size_t bytes) {
    if (m_error) return false;
    const char* p = static_cast<const char*>(data);
    for (std::size_t done = 0; done < bytes;) {
        const ssize_t n = ::write(m_fd, p + done, bytes - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            m_error = n < 0 ? errno : ENOSPC;
            return false;
        }
        done += std::size_t(n);
        m_position += n;
    }
    m_extent = std::max(m_extent, m_position);
    return true;
}

bool StagedFile::seek(qint64 offset) {
    if (m_error) return false;
    if (::lseek(m_fd, off_t(offset), SEEK_SET) < 0) {
        m_error = errno;
        return false;
    }
    m_position = offset;
    return true;
}

StagedWrite::StagedWrite(const QString& userPath) : m_user(userPath), m_target(checkOutput(userPath)) {
    sweep(QFileInfo(m_target).absolutePath());
}

StagedWrite::~StagedWrite() {
    for (auto& f : m_files) {
        if (f->m_fd >= 0) ::close(f->m_fd);
        if (!f->m_placed) ::unlink(local(f->m_temp).constData());
        releaseSlot(f->m_slot);
    }
}

void StagedWrite::fail(const QString& why) const { io::fail(m_user, why); }

StagedFile& StagedWrite::stage(const QString& finalPath) {
    static std::atomic<int> counter{0};
    const QString absolute = QFileInfo(finalPath).absoluteFilePath();
    const bool isTarget = finalPath == m_user || absolute == QFileInfo(m_user).absoluteFilePath() || absolute == m_target;
    auto f = std::make_unique<StagedFile>();
    f->m_final = isTarget ? m_target : checkOutput(finalPath);
    const QFileInfo fin(f->m_final);
    for (int attempt = 0; f->m_fd < 0; ++attempt) {
        f->m_temp = QString("%1/.%2%3%4-%5").arg(fin.absolutePath(), fin.fileName().left(160), kTempTag)
                        .arg(::getpid()).arg(counter++);
        // named to the signal handler before the file exists: a signal
        // between the two finds a name with no file, never a file it does
        // not know (under load a kill there left the staging file behind)
        f->m_slot = claimSlot(local(f->m_temp));
        f->m_fd = ::open(local(f->m_temp).constData(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);   // umask applies
        if (f->m_fd >= 0) break;
        const int err = errno;
        releaseSlot(f->m_slot);
        if (err != EEXIST || attempt > 100) fail("cannot write in " + fin.absolutePath() + ": " + reason(err));
    }
    m_files.push_back(std::move(f));
    return *m_files.back();
}

QString StagedWrite::writeError() const {
    for (const auto& f : m_files)
        if (f->m_error) return reason(f->m_error);
    return {};
}

StagedFile* StagedWrite::staged(const QString& path) {
    const QString absolute = QFileInfo(path).absoluteFilePath();
    for (auto& f : m_files)
        if (f->m_final == absolute || f->m_temp == absolute || (path == m_user && f->m_final == m_target)) return f.get();
    return nullptr;
}

void StagedWrite::verify(StagedFile& f) const {
    const QString keep = QFileInfo::exists(f.m_final) ? " (the old file is kept)" : "";
    if (f.m_error) fail("cannot write: " + reason(f.m_error) + keep);
    if (f.external) {   // a library may have replaced the file we made: check the one at the name
        ::close(f.m_fd);
        f.m_fd = ::open(local(f.m_temp).constData(), O_RDONLY | O_CLOEXEC);
        if (f.m_fd < 0) fail("cannot check what was written: " + reason(errno));
    }
    if (::fsync(f.m_fd) != 0) fail("cannot write: " + reason(errno) + keep);
    struct stat st {};
    if (::fstat(f.m_fd, &st) != 0) fail("cannot check what was written: " + reason(errno));
    if (f.external ? st.st_size == 0 : st.st_size != f.m_extent)
        fail(QString("only %1 of %2 bytes reached the disk%3").arg(st.st_size).arg(f.m_extent).arg(keep));
    struct stat old {};
    if (::stat(local(f.m_final).constData(), &old) == 0) {
        ::fchmod(f.m_fd, old.st_mode & 07777);   // a replaced file keeps its permissions ...
        if (::geteuid() == 0 && ::fchown(f.m_fd, old.st_uid, old.st_gid) != 0) {}   // ... and, for root, its owner
    }
    const int fd = f.m_fd;
    f.m_fd = -1;
    if (::close(fd) != 0) fail("cannot write: " + reason(errno) + keep);
}

void StagedWrite::commit() {
    for (auto& f : m_files) verify(*f);
    // every destination is checked before the first rename, so a refusal leaves all old files
    for (auto& f : m_files) {
        struct stat st {};
        if (::stat(local(f->m_final).constData(), &st) == 0 && !S_ISREG(st.st_mode))
            io::fail(f->m_final, notRegular(st) + ", not a file that can be replaced");
    }
    // side files first: the main file, last, is what names them
    std::vector<StagedFile*> order;
    for (auto& f : m_files)
        if (f->m_final != m_target) order.push_back(f.get());
    for (auto& f : m_files)
        if (f->m_final == m_target) order.push_back(f.get());
    for (StagedFile* f : order) {
        if (std::rename(local(f->m_temp).constData(), local(f->m_final).constData()) != 0)
            fail("cannot put the file in place: " + reason(errno));
        f->m_placed = true;
        releaseSlot(f->m_slot);
    }
    const int dir = ::open(local(QFileInfo(m_target).absolutePath()).constData(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dir >= 0) {
        ::fsync(dir);   // the rename itself survives a power cut
        ::close(dir);
    }
}

void writeFileAtomically(const QString& path, const QByteArray& data) {
    StagedWrite w(path);
    w.stage(w.target()).write(data);
    w.commit();
}

void installSignalCleanup() {
    struct sigaction sa {};
    sa.sa_handler = removeStagedAndDie;
    sigemptyset(&sa.sa_mask);
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) ::sigaction(sig, &sa, nullptr);
    ::signal(SIGXFSZ, SIG_IGN);
}

void resetSignalCleanup() {
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) ::signal(sig, SIG_DFL);
}

}  // namespace surfel::model::io
