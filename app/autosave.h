// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Autosave and crash recovery. While the editor runs, a scene with unsaved
/// changes is written at an interval to a recovery file of its own session
/// (atomically, in the background); a clean exit removes it. Each session
/// holds a lock file, so on the next start the files of sessions whose
/// process is gone (crashed, killed, power lost) are the ones to offer.

#include "model/world.h"

#include <QDateTime>
#include <QFuture>
#include <QLockFile>
#include <QString>
#include <memory>

namespace surfel::app {

/// A recovery file left by a session that did not end cleanly.
struct Recovery {
    QString scenePath;      ///< the autosaved scene
    QString originalPath;   ///< the file the scene came from; empty when untitled
    QDateTime saved;        ///< when it was autosaved
};

class Autosaver {
public:
    /// `dir` empty: $SURFEL_RECOVERY_DIR, else the user's application data folder.
    explicit Autosaver(QString dir = {});
    ~Autosaver();   ///< a clean end: the session's files go

    static QString defaultDir();
    /// $SURFEL_AUTOSAVE_MS, else a minute.
    static int defaultIntervalMs();
    QString dir() const { return m_dir; }
    QString scenePath() const { return m_scene; }

    /// Writes the world in the background, unless the previous write is still
    /// running (then false). The scene file is replaced atomically.
    bool save(model::World world, const QString& originalPath);
    /// No unsaved changes: the recovery file is not needed.
    void discard();
    /// Waits for a write in flight.
    void wait();

    /// Recovery files of sessions whose process is gone (their lock is
    /// stale), newest first. A dead session that left no whole scene (killed
    /// before its first autosave finished) has nothing to offer: its debris
    /// goes.
    static std::vector<Recovery> orphans(const QString& dir);
    /// Removes all of an orphan's files, the temporaries of a save cut short
    /// included (after recovering or declining it).
    static void remove(const Recovery& r);

private:
    QString m_dir, m_scene, m_meta;
    std::unique_ptr<QLockFile> m_lock;
    QFuture<void> m_write;
};

}  // namespace surfel::app
