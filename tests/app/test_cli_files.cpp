// SPDX-License-Identifier: GPL-3.0-or-later
// The command line against a hostile file system, as a user meets one: full
// disks, read-only and symlinked targets, devices and FIFOs, endless and huge
// inputs, missing folders, kills mid-write. Whatever happens, the old file is
// whole and the error is one line naming the user's path.
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QElapsedTimer>
#include <QProcess>
#include <QRegularExpression>
#include <QStandardPaths>
#include <QStorageInfo>
#include <QTemporaryDir>
#include <QThread>
#include <QtTest>
#include <cmath>
#include <csignal>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

namespace {

struct Run {
    int code = -1;
    QString out, err;
    bool finished = false;
};

Run surfel(const QStringList& args, int timeoutMs = 120000, const QString& cwd = {}) {
    QProcess p;
    if (!cwd.isEmpty()) p.setWorkingDirectory(cwd);
    p.start(SURFEL_EXE, args);
    Run r;
    r.finished = p.waitForFinished(timeoutMs);
    if (!r.finished) {
        p.kill();
        p.waitForFinished();
    }
    r.code = p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1;
    r.out = QString::fromUtf8(p.readAllStandardOutput());
    r.err = QString::fromUtf8(p.readAllStandardError());
    return r;
}

QByteArray contents(const QString& path) {
    QFile f(path);
    return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

void write(const QString& path, const QByteArray& data) {
    QFile f(path);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write(data);
}

/// Every entry of a folder, hidden ones included.
QStringList entries(const QString& dir) {
    return QDir(dir).entryList(QDir::AllEntries | QDir::Hidden | QDir::System | QDir::NoDotAndDotDot);
}

/// The one-line refusal every case expects: exit 2, "surfel: PATH: ...".
bool refused(const Run& r, const QString& path, const QString& why, QString& complaint) {
    complaint = QString("exit %1, stderr: %2").arg(r.code).arg(r.err);
    return r.finished && r.code == 2 && r.err.startsWith("surfel: " + path + ": ") && r.err.count('\n') == 1 &&
           r.err.contains(why) && !r.err.contains(".surfel-tmp-");
}

#define QVERIFY_REFUSED(run, path, why)                                \
    do {                                                               \
        QString complaint_;                                            \
        QVERIFY2(refused(run, path, why, complaint_), qPrintable(complaint_)); \
    } while (0)

/// Fills the file system at `dir` through `filler` until `keep` bytes are left.
void fillUpTo(const QString& filler, const QString& dir, qint64 keep) {
    QFile f(filler);
    QVERIFY(f.open(QIODevice::Append));
    const QByteArray block(4096, 'x');
    while (true) {
        QStorageInfo info(dir);
        info.refresh();
        if (info.bytesAvailable() <= keep) break;
        if (f.write(block.left(int(std::min<qint64>(4096, info.bytesAvailable() - keep)))) <= 0 || !f.flush()) break;
    }
}

}  // namespace

class TestCliFiles : public QObject {
    Q_OBJECT
private slots:
    void initTestCase();
    void cleanupTestCase();
    void aFullDiskKeepsTheOldFile_data();
    void aFullDiskKeepsTheOldFile();
    void aFileSizeLimitKeepsTheOldFile();
    void outputsAreCheckedBeforeTheWork();
    void whatIsAtThePathIsRespected();
    void readersAreBounded();
    void staleStagingFilesAreSwept();
    void aKillMidWriteLeavesNoStagingFile();
    void farModelsKeepTheirPrecision();
    void smallCommandsTellTheTruth();
    void progressGoesToATerminalOnly();

private:
    QTemporaryDir m_dir;
    QString m_small, m_big, m_points;
};

void TestCliFiles::initTestCase() {
    QVERIFY(m_dir.isValid());
    m_small = m_dir.filePath("small.surfel");
    m_big = m_dir.filePath("big.surfel");
    m_points = m_dir.filePath("points.xyz");
    QCOMPARE(surfel({"new", "sheet", "--count", "100", "-o", m_small}).code, 0);
    QCOMPARE(surfel({"new", "sheet", "--count", "2000", "-o", m_big}).code, 0);
    QByteArray xyz;
    for (int i = 0; i < 400; ++i) {   // a patch of a sphere
        const double u = (i % 20) / 19.0 - 0.5, v = (i / 20) / 19.0 - 0.5;
        xyz += QString("%1 %2 %3\n").arg(u).arg(v).arg(std::sqrt(4 - u * u - v * v)).toUtf8();
    }
    write(m_points, xyz);
}

void TestCliFiles::cleanupTestCase() {
    // a mount left by a failed case would keep the temporary folder
    QFile mounts("/proc/mounts");
    const QByteArray mounted = mounts.open(QIODevice::ReadOnly) ? mounts.readAll() : QByteArray();
    for (const QString& d : QDir(m_dir.path()).entryList({"disk-*"}, QDir::Dirs))
        if (mounted.contains(QFile::encodeName(m_dir.filePath(d)) + ' ')) QProcess::execute("umount", {m_dir.filePath(d)});
}

// Each format, on a small tmpfs: a new file that does not fit, then a disk
// already full. Both times the command exits 2 with the disk's reason, the
// old file is byte for byte what it was, and nothing else is left.
void TestCliFiles::aFullDiskKeepsTheOldFile_data() {
    QTest::addColumn<QString>("name");
    QTest::addColumn<QStringList>("small");   // writes the old file
    QTest::addColumn<QStringList>("big");     // a new file of tens of kilobytes at least
    const auto exportTo = [this](const QString& scene, const QStringList& extra) {
        return QStringList{"export", scene, "-o", "OUT"} + extra;
    };
    for (const char* ext : {"obj", "ply", "stl", "gltf", "glb", "dae", "3mf"})
        QTest::newRow(ext) << QString("old.") + ext << exportTo(m_small, {}) << exportTo(m_big, {});
    QTest::newRow("plyb") << "old.ply" << exportTo(m_small, {"--format", "plyb"}) << exportTo(m_big, {"--format", "plyb"});
    QTest::newRow("stlb") << "old.stl" << exportTo(m_small, {"--format", "stlb"}) << exportTo(m_big, {"--format", "stlb"});
    QTest::newRow("scene") << "old.surfel" << QStringList{"relax", m_small, "--steps", "1", "-o", "OUT"}
                           << QStringList{"relax", m_big, "--steps", "1", "-o", "OUT"};
    QTest::newRow("png") << "old.png" << QStringList{"render", m_small, "--size", "32x32", "-o", "OUT"}
                         << QStringList{"render", m_big, "--size", "1200x900", "--mode", "discs", "-o", "OUT"};
    // a report is smaller than a page of tmpfs: only the full disk applies
    QTest::newRow("report") << "old.json" << QStringList{"fit", m_points, "-o", "KEEP/fit.ply", "--report", "OUT"} << QStringList{};
}

void TestCliFiles::aFullDiskKeepsTheOldFile() {
    QFETCH(QString, name);
    QFETCH(QStringList, small);
    QFETCH(QStringList, big);
    if (::geteuid() != 0) QSKIP("mounting a small tmpfs needs root; aFileSizeLimitKeepsTheOldFile covers a write cut short");
    const QString disk = m_dir.filePath("disk-" + QString(QTest::currentDataTag()));
    QVERIFY(QDir().mkpath(disk));
    if (QProcess::execute("mount", {"-t", "tmpfs", "-o", "size=1m", "tmpfs", disk}) != 0)
        QSKIP("cannot mount a tmpfs here (a container without CAP_SYS_ADMIN)");
    const QString target = disk + "/" + name;
    const auto with = [&](QStringList args) {
        for (QString& a : args) a.replace("OUT", target).replace("KEEP", m_dir.path());
        return args;
    };
    QCOMPARE(surfel(with(small)).code, 0);
    const QStringList before = entries(disk);
    const QByteArray old = contents(target);
    QVERIFY(!old.isEmpty());
    // first 16 KiB left, less than the new file needs; then nothing left
    const std::pair<qint64, QStringList> phases[] = {{16 * 1024, big}, {0, small}};
    for (const auto& [room, args] : phases) {
        if (args.isEmpty()) continue;
        fillUpTo(disk + "/.filler", disk, room);
        const Run r = surfel(with(args));
        QVERIFY_REFUSED(r, target, "no space left on device");
        QCOMPARE(contents(target), old);
        QStringList after = entries(disk);
        after.removeAll(".filler");
        QCOMPARE(after, before);
    }
    QCOMPARE(QProcess::execute("umount", {disk}), 0);
}

// Without root: a file size limit (RLIMIT_FSIZE) cuts the write short just
// as a full disk does.
void TestCliFiles::aFileSizeLimitKeepsTheOldFile() {
    const QString target = m_dir.filePath("limited.stl");
    QCOMPARE(surfel({"export", m_small, "-o", target}).code, 0);
    const QByteArray old = contents(target);
    QProcess p;
    p.setChildProcessModifier([] {
        const rlimit cap{64 * 1024, 64 * 1024};
        ::setrlimit(RLIMIT_FSIZE, &cap);
    });
    p.start(SURFEL_EXE, {"export", m_big, "-o", target});
    QVERIFY(p.waitForFinished(120000));
    const QString err = QString::fromUtf8(p.readAllStandardError());
    QCOMPARE(p.exitStatus(), QProcess::NormalExit);   // SIGXFSZ does not kill it
    QCOMPARE(p.exitCode(), 2);
    QVERIFY2(err.startsWith("surfel: " + target + ": cannot write: file too large"), qPrintable(err));
    QCOMPARE(contents(target), old);
    QCOMPARE(QDir(m_dir.path()).entryList({".*surfel-tmp*"}, QDir::Hidden | QDir::Files).size(), 0);
}

// A missing folder, a folder or a device at the path: refused at once, not
// after the steps or the fit (a relax of 10^8 steps would run for hours).
void TestCliFiles::outputsAreCheckedBeforeTheWork() {
    const QString nodir = m_dir.filePath("nodir/x.surfel");
    Run r = surfel({"relax", m_big, "--steps", "100000000", "-o", nodir}, 60000);
    QVERIFY_REFUSED(r, nodir, "does not exist");
    const QString mesh = m_dir.filePath("fitted.ply"), report = m_dir.filePath("nodir/r.json");
    r = surfel({"fit", m_points, "-o", mesh, "--report", report});
    QVERIFY_REFUSED(r, report, "does not exist");
    r = surfel({"fit", m_points, "-o", m_dir.filePath("nodir/f.ply")});
    QVERIFY_REFUSED(r, m_dir.filePath("nodir/f.ply"), "does not exist");
    QVERIFY(!r.out.contains("fitted"));
    QVERIFY(!QFileInfo::exists(mesh));   // not written and then failed: nothing written
    const QString folder = m_dir.filePath("d.gltf");
    QVERIFY(QDir().mkpath(folder));
    r = surfel({"export", m_small, "-o", folder});
    QVERIFY_REFUSED(r, folder, "is a folder");
    QVERIFY(!QFileInfo::exists(m_dir.filePath("d.bin")));   // no side file either
    r = surfel({"render", m_big, "--steps", "100000000", "-o", "/dev/null"}, 60000);
    QVERIFY_REFUSED(r, "/dev/null", "is a device");
    r = surfel({"run", ":weld", "-o", m_dir.filePath("none/w.surfel")}, 60000);
    QVERIFY_REFUSED(r, m_dir.filePath("none/w.surfel"), "does not exist");
}

void TestCliFiles::whatIsAtThePathIsRespected() {
    // a symlink is written through and stays a link, also when it dangles
    const QString real = m_dir.filePath("real.obj"), link = m_dir.filePath("link.obj");
    QVERIFY(QFile::link(real, link));
    QCOMPARE(surfel({"export", m_small, "-o", link}).code, 0);
    QVERIFY(QFileInfo(link).isSymLink());
    QVERIFY(contents(real).startsWith("# written by Surfel"));
    QCOMPARE(surfel({"export", m_big, "-o", link}).code, 0);
    QVERIFY(QFileInfo(link).isSymLink());
    QVERIFY(contents(real).size() > 100000);
    // a read-only file is refused, even for root
    const QString ro = m_dir.filePath("ro.surfel");
    write(ro, "old");
    QVERIFY(QFile::setPermissions(ro, QFile::ReadOwner | QFile::ReadGroup | QFile::ReadOther));
    Run r = surfel({"new", "sheet", "-o", ro});
    QVERIFY_REFUSED(r, ro, "is read-only (mode 0444)");
    QCOMPARE(contents(ro), QByteArray("old"));
    r = surfel({"export", m_small, "-o", m_dir.filePath("ro.obj")});
    QCOMPARE(r.code, 0);
    QVERIFY(QFile::setPermissions(m_dir.filePath("ro.obj"), QFile::ReadOwner));
    r = surfel({"export", m_small, "-o", m_dir.filePath("ro.obj")});
    QVERIFY_REFUSED(r, m_dir.filePath("ro.obj"), "read-only");
    // a replaced file keeps its permissions
    for (mode_t mode : {mode_t(0600), mode_t(0640), mode_t(0604)}) {
        const QString kept = m_dir.filePath(QString("mode-%1.ply").arg(mode, 0, 8));
        QCOMPARE(surfel({"export", m_small, "-o", kept}).code, 0);
        QCOMPARE(::chmod(QFile::encodeName(kept).constData(), mode), 0);
        QCOMPARE(surfel({"export", m_big, "-o", kept}).code, 0);
        struct stat st {};
        QCOMPARE(::stat(QFile::encodeName(kept).constData(), &st), 0);
        QCOMPARE(st.st_mode & 07777, mode);
    }
    // a FIFO is refused without blocking, a device node stays a device
    const QString fifo = m_dir.filePath("pipe.stl");
    QCOMPARE(::mkfifo(QFile::encodeName(fifo).constData(), 0644), 0);
    r = surfel({"export", m_small, "-o", fifo}, 30000);
    QVERIFY_REFUSED(r, fifo, "is a named pipe (FIFO)");
    QString device = "/dev/null";
    if (::geteuid() == 0) {
        device = m_dir.filePath("null-node");
        QCOMPARE(::mknod(QFile::encodeName(device).constData(), S_IFCHR | 0666, makedev(1, 3)), 0);
    }
    r = surfel({"new", "sheet", "-o", device});
    QVERIFY_REFUSED(r, device, "is a device");
    struct stat st {};
    QCOMPARE(::stat(QFile::encodeName(device).constData(), &st), 0);
    QVERIFY(S_ISCHR(st.st_mode));
}

void TestCliFiles::readersAreBounded() {
    // an endless input and a FIFO are refused before a byte is read
    Run r = surfel({"info", "/dev/zero"}, 30000);
    QVERIFY_REFUSED(r, "/dev/zero", "is a device, not a scene file");
    const QString fifoScene = m_dir.filePath("in.surfel"), fifoPoints = m_dir.filePath("in.xyz");
    QCOMPARE(::mkfifo(QFile::encodeName(fifoScene).constData(), 0644), 0);
    QCOMPARE(::mkfifo(QFile::encodeName(fifoPoints).constData(), 0644), 0);
    r = surfel({"info", fifoScene}, 30000);
    QVERIFY_REFUSED(r, fifoScene, "is a named pipe (FIFO)");
    r = surfel({"fit", fifoPoints, "-o", m_dir.filePath("f.ply")}, 30000);
    QVERIFY_REFUSED(r, fifoPoints, "is a named pipe (FIFO)");
    r = surfel({"info", m_dir.filePath("in.xyz")}, 30000);
    QVERIFY_REFUSED(r, fifoPoints, "is a named pipe (FIFO)");
    // sparse junk of 2 GB (no disk used) and of 64 MB: refused from their size or first line,
    // well inside the 30 s these runs may take (reading 2 GB took 58 s and 4.2 GB of memory)
    for (qint64 size : {qint64(2) << 30, qint64(64) << 20}) {
        for (const char* ext : {"xyz", "surfel", "ply"}) {
            const QString junk = m_dir.filePath(QString("junk-%1.%2").arg(size).arg(ext));
            QFile f(junk);
            QVERIFY(f.open(QIODevice::WriteOnly) && f.resize(size));
            f.close();
            r = surfel({"info", junk}, 30000);
            QVERIFY_REFUSED(r, junk, "");
            QFile::remove(junk);
        }
    }
    // a line without end is refused after its first 4 KiB
    const QString oneLine = m_dir.filePath("one-line.xyz");
    write(oneLine, QByteArray(1 << 20, '1'));
    r = surfel({"info", oneLine});
    QVERIFY_REFUSED(r, oneLine, "line 1 is longer than 4096 characters");
}

// A staging file left by a process that was killed (SIGKILL cannot be
// caught) is removed by the next write into that folder; one of a live
// process is not.
void TestCliFiles::staleStagingFilesAreSwept() {
    const QString dir = m_dir.filePath("sweep");
    QVERIFY(QDir().mkpath(dir));
    QProcess gone;
    gone.start("true");
    QVERIFY(gone.waitForFinished());
    const qint64 deadPid = gone.processId() ? gone.processId() : 999999;
    QProcess::execute("true");
    const QString stale = QString("%1/.x.obj.surfel-tmp-%2-0").arg(dir).arg(deadPid);
    const QString live = QString("%1/.y.obj.surfel-tmp-%2-0").arg(dir).arg(QCoreApplication::applicationPid());
    write(stale, "half a mesh");
    write(live, "being written");
    QCOMPARE(surfel({"export", m_small, "-o", dir + "/x.obj"}).code, 0);
    QVERIFY(!QFileInfo::exists(stale));
    QVERIFY(QFileInfo::exists(live));
    QCOMPARE(entries(dir), (QStringList{".y.obj.surfel-tmp-" + QString::number(QCoreApplication::applicationPid()) + "-0", "x.obj"}));
}

// SIGTERM (and Ctrl-C) while the file is being written: the staging file
// goes with the process, the old file stays.
void TestCliFiles::aKillMidWriteLeavesNoStagingFile() {
    const QString scene = m_dir.filePath("huge.surfel"), target = m_dir.filePath("kill/huge.ply");
    QVERIFY(QDir().mkpath(m_dir.filePath("kill")));
    QCOMPARE(surfel({"new", "sheet", "--count", "150000", "-o", scene}).code, 0);
    write(target, "old");
    bool caught = false;
    for (int attempt = 0; attempt < 5 && !caught; ++attempt) {
        QProcess p;
        p.start(SURFEL_EXE, {"export", scene, "-o", target});
        QVERIFY(p.waitForStarted());
        // wait for the staging file to appear, then stop the process
        QElapsedTimer clock;
        clock.start();
        while (p.state() == QProcess::Running && clock.elapsed() < 120000) {
            if (!QDir(m_dir.filePath("kill")).entryList({".*surfel-tmp*"}, QDir::Hidden | QDir::Files).isEmpty()) {
                ::kill(pid_t(p.processId()), attempt % 2 ? SIGINT : SIGTERM);
                caught = true;
                break;
            }
            QThread::usleep(200);
        }
        QVERIFY(p.waitForFinished(120000));
        if (caught) QCOMPARE(p.exitStatus(), QProcess::CrashExit);
    }
    QVERIFY2(caught, "the export never showed its staging file before finishing");
    QCOMPARE(contents(target), QByteArray("old"));
    QCOMPARE(entries(m_dir.filePath("kill")), QStringList{"huge.ply"});
}

// A sphere of radius 5 at x = 1e9: float32 keeps every x a multiple of 64.
// PLY and OBJ write doubles then; formats that cannot are refused.
void TestCliFiles::farModelsKeepTheirPrecision() {
    const QString points = m_dir.filePath("far.xyz");
    QByteArray xyz;
    const int n = 300;
    for (int i = 0; i < n; ++i) {   // a Fibonacci sphere
        const double y = 1 - 2 * (i + 0.5) / n, r = std::sqrt(1 - y * y), t = M_PI * (3 - std::sqrt(5.0)) * i;
        xyz += QByteArray::number(1e9 + 5 * r * std::cos(t), 'g', 17) + " " + QByteArray::number(5 * y, 'g', 17) + " " +
               QByteArray::number(5 * r * std::sin(t), 'g', 17) + "\n";
    }
    write(points, xyz);
    const QString obj = m_dir.filePath("far.obj");
    QCOMPARE(surfel({"fit", points, "-o", obj}).code, 0);
    // the area from the file's own numbers, read here in double
    std::vector<std::array<double, 3>> v;
    double area = 0;
    for (const QByteArray& line : contents(obj).split('\n')) {
        const QList<QByteArray> w = line.split(' ');
        if (w[0] == "v") v.push_back({w[1].toDouble(), w[2].toDouble(), w[3].toDouble()});
        if (w[0] != "f") continue;
        std::array<double, 3> c[3];
        for (int k = 0; k < 3; ++k) c[k] = v[std::size_t(w[k + 1].split('/')[0].toInt() - 1)];
        double e1[3], e2[3];
        for (int d = 0; d < 3; ++d) e1[d] = c[1][d] - c[0][d], e2[d] = c[2][d] - c[0][d];
        const double x = e1[1] * e2[2] - e1[2] * e2[1], y = e1[2] * e2[0] - e1[0] * e2[2], z = e1[0] * e2[1] - e1[1] * e2[0];
        area += 0.5 * std::sqrt(x * x + y * y + z * z);
    }
    QVERIFY2(std::abs(area - 4 * M_PI * 25) < 0.03 * 4 * M_PI * 25, qPrintable(QString("area %1").arg(area)));
    const QString ply = m_dir.filePath("far.ply");
    QCOMPARE(surfel({"fit", points, "-o", ply}).code, 0);
    QVERIFY(contents(ply).contains("property double x\n"));
    const QString stl = m_dir.filePath("far.stl");
    const Run r = surfel({"fit", points, "-o", stl});
    QVERIFY_REFUSED(r, stl, "too far from the origin for this format's single precision");
    QVERIFY(!QFileInfo::exists(stl));
    // near the origin the files stay single precision
    const QString near = m_dir.filePath("near.ply");
    QCOMPARE(surfel({"export", m_small, "-o", near}).code, 0);
    QVERIFY(contents(near).contains("property float x\n"));
}

void TestCliFiles::smallCommandsTellTheTruth() {
    Run r = surfel({"--version"});
    QCOMPARE(r.code, 0);
    QVERIFY2(r.out.startsWith("surfel "), qPrintable(r.out));
    for (const char* cmd : {"new", "relax", "run", "info", "export", "fit", "render"}) {
        r = surfel({cmd, "--help"});
        QCOMPARE(r.code, 0);
        QVERIFY2(r.out.startsWith(QString("usage: surfel ") + cmd), qPrintable(r.out));
        QVERIFY2(!r.out.contains(SURFEL_EXE), qPrintable(r.out));
    }
    // a file named like a command does not send the command to the editor
    const QString cwd = m_dir.filePath("cwd");
    QVERIFY(QDir().mkpath(cwd));
    for (const char* cmd : {"fit", "render", "new"}) write(cwd + "/" + cmd, "");
    r = surfel({"fit", m_points, "-o", m_dir.filePath("cwd-fit.ply")}, 120000, cwd);
    QCOMPARE(r.code, 0);
    QVERIFY(QFileInfo::exists(m_dir.filePath("cwd-fit.ply")));
    // a camera that is not a number renders nothing
    r = surfel({"render", m_small, "--camera", "nan,0", "-o", m_dir.filePath("nan.png")});
    QCOMPARE(r.code, 2);
    QVERIFY(r.err.contains("--camera"));
    QVERIFY(!QFileInfo::exists(m_dir.filePath("nan.png")));
    // a scene that its own reader would refuse is not written
    const QString far = m_dir.filePath("r0.surfel");
    r = surfel({"new", "sphere", "--r0", "1e12", "-o", far});
    QVERIFY_REFUSED(r, far, "too far from the origin");
    QVERIFY(!QFileInfo::exists(far));
    // a byte order mark is not a number
    const QString bom = m_dir.filePath("bom.xyz");
    write(bom, "\xEF\xBB\xBF" "0 0 0\n1 0 0\n0 1 0\n0 0 1\n");
    r = surfel({"info", bom, "--json"});
    QCOMPARE(r.code, 0);
    QVERIFY2(r.out.contains("\"vertices\":4"), qPrintable(r.out));
    // a timeline of 2^53 steps is not played without --steps
    r = surfel({"new", "weld", "-o", m_dir.filePath("weld.surfel")});
    QCOMPARE(r.code, 0);
    QString scene = QString::fromUtf8(contents(m_dir.filePath("weld.surfel")));
    QVERIFY(scene.contains(QRegularExpression("\"length\":\\s*\\d+")));
    scene.replace(QRegularExpression("\"length\":\\s*\\d+"), "\"length\": 9007199254740992");
    const QString endless = m_dir.filePath("endless.surfel");
    write(endless, scene.toUtf8());
    r = surfel({"run", endless, "-o", m_dir.filePath("endless-out.surfel")}, 30000);
    QVERIFY_REFUSED(r, endless, "more than the 10000000 that run plays unless asked");
    r = surfel({"run", endless, "--steps", "3", "-o", m_dir.filePath("endless-out.surfel")});
    QCOMPARE(r.code, 0);
}

// Long commands show how far they are on a terminal, and stay quiet when
// their output is read by a program.
void TestCliFiles::progressGoesToATerminalOnly() {
    const QStringList relax{"relax", m_big, "--steps", "1500"};
    const Run piped = surfel(relax);
    QCOMPARE(piped.code, 0);
    QCOMPARE(piped.err, QString());
    if (QStandardPaths::findExecutable("script").isEmpty()) QSKIP("no 'script' to give the command a terminal");
    QProcess p;   // script(1) runs the command on a pseudo-terminal
    p.start("script", {"-qec", QString("'%1' %2").arg(SURFEL_EXE, relax.join(' ')), "/dev/null"});
    QVERIFY(p.waitForFinished(120000));
    const QString tty = QString::fromUtf8(p.readAllStandardOutput());
    QCOMPARE(p.exitCode(), 0);
    QVERIFY2(tty.contains("relax: 1 of 1500 steps (0%)"), qPrintable(tty));
    QVERIFY2(tty.contains("1500 steps in"), qPrintable(tty));
}

QTEST_GUILESS_MAIN(TestCliFiles)
#include "test_cli_files.moc"
