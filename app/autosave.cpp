// SPDX-License-Identifier: GPL-3.0-or-later
#include "autosave.h"

#include "model/io/scene_file.h"

#include <QCoreApplication>
#include <QDir>
#include <QFile>
#include <QJsonDocument>
#include <QJsonObject>
#include <QStandardPaths>
#include <QtConcurrent>
#include <algorithm>
#include <atomic>

namespace surfel::app {

namespace {

/// session-<pid>-<n>: one process may have several windows (tests do).
QString sessionBase(const QString& dir) {
    static std::atomic<int> next{0};
    return QString("%1/session-%2-%3").arg(dir).arg(QCoreApplication::applicationPid()).arg(next++);
}

void writeMeta(const QString& path, const QString& original) {
    model::io::writeFileAtomically(path, QJsonDocument(QJsonObject{{"original", original},
                                                                   {"saved", QDateTime::currentDateTimeUtc().toString(Qt::ISODateWithMs)}})
                                             .toJson(QJsonDocument::Compact));
}

}  // namespace

QString Autosaver::defaultDir() {
    const QByteArray env = qgetenv("SURFEL_RECOVERY_DIR");
    if (!env.isEmpty()) return QString::fromLocal8Bit(env);
    return QStandardPaths::writableLocation(QStandardPaths::AppLocalDataLocation) + "/recovery";
}

int Autosaver::defaultIntervalMs() {
    bool ok = false;
    const int ms = qEnvironmentVariableIntValue("SURFEL_AUTOSAVE_MS", &ok);
    return ok && ms > 0 ? ms : 60'000;
}

Autosaver::Autosaver(QString dir) : m_dir(dir.isEmpty() ? defaultDir() : std::move(dir)) {
    QDir().mkpath(m_dir);
    const QString base = sessionBase(m_dir);
    m_scene = base + ".surfel";
    m_meta = base + ".json";
    m_lock = std::make_unique<QLockFile>(base + ".lock");
    m_lock->setStaleLockTime(0);   // stale means: its process is gone
    m_lock->tryLock(0);
}

Autosaver::~Autosaver() {
    discard();
    if (m_lock) m_lock->unlock();
}

bool Autosaver::save(model::World world, const QString& originalPath) {
    if (m_write.isRunning()) return false;
    const QString scene = m_scene, meta = m_meta;
    m_write = QtConcurrent::run([world = std::move(world), scene, meta, originalPath] {
        try {
            model::io::saveScene(world, scene);   // staged: the old autosave stays until the new one is whole
            writeMeta(meta, originalPath);
        } catch (const model::io::FileError&) {
            // a full disk must not stop the editor; the next interval tries again
        }
    });
    return true;
}

void Autosaver::wait() { m_write.waitForFinished(); }

void Autosaver::discard() {
    wait();
    QFile::remove(m_scene);
    QFile::remove(m_meta);
}

namespace {

/// "session-12-0" of "session-12-0.surfel.a1B2c3".
QString sessionOf(const QString& fileName) { return fileName.section('.', 0, 0); }

/// Every file of one session: its scene, meta and lock, and the temporaries
/// of a save killed mid-write by an older version (QSaveFile named them "<file>.XXXXXX" where the
/// file system cannot make unnamed ones).
QStringList filesOfSession(const QDir& d, const QString& session) {
    QStringList out;
    for (const QString& name : d.entryList({session + ".*"}, QDir::Files | QDir::Hidden)) out << d.filePath(name);
    return out;
}

bool sessionAlive(const QDir& d, const QString& session) {
    QLockFile lock(d.filePath(session + ".lock"));
    lock.setStaleLockTime(0);
    if (!lock.tryLock(0)) return true;
    lock.unlock();
    return false;
}

Recovery recoveryOf(const QDir& d, const QString& session) {
    Recovery r;
    r.scenePath = d.filePath(session + ".surfel");
    QFile meta(d.filePath(session + ".json"));
    if (meta.open(QIODevice::ReadOnly)) {
        const QJsonObject o = QJsonDocument::fromJson(meta.readAll()).object();
        r.originalPath = o["original"].toString();
        r.saved = QDateTime::fromString(o["saved"].toString(), Qt::ISODateWithMs);
    }
    if (!r.saved.isValid()) r.saved = QFileInfo(r.scenePath).lastModified();
    return r;
}

}  // namespace

std::vector<Recovery> Autosaver::orphans(const QString& dir) {
    std::vector<Recovery> out;
    const QDir d(dir);
    QStringList sessions;
    for (const QString& name : d.entryList({"session-*"}, QDir::Files | QDir::Hidden))
        if (!sessions.contains(sessionOf(name))) sessions << sessionOf(name);
    for (const QString& session : sessions) {
        if (sessionAlive(d, session)) continue;
        if (QFileInfo::exists(d.filePath(session + ".surfel")))
            out.push_back(recoveryOf(d, session));
        else   // killed before its first autosave was whole: nothing to offer, only debris
            for (const QString& f : filesOfSession(d, session)) QFile::remove(f);
    }
    std::sort(out.begin(), out.end(), [](const Recovery& a, const Recovery& b) { return a.saved > b.saved; });
    return out;
}

void Autosaver::remove(const Recovery& r) {
    const QFileInfo scene(r.scenePath);
    for (const QString& f : filesOfSession(scene.dir(), sessionOf(scene.fileName()))) QFile::remove(f);
}

}  // namespace surfel::app
