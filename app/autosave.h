// Autosave of the session being edited, and its recovery after a crash. Every interval (60 s)
// the window's session, when modified, is serialised on the UI thread (cheap) and written on
// this object's own thread: temporary file, fsync, rename, so the UI never waits for the disk.
// The thread does one job at a time, in the order asked: a newer session waiting replaces an
// older one not yet written, and removing the file (discard) waits there behind the write in
// flight, so that write cannot bring the file back. Destruction waits for what is queued. One
// running instance owns the file (a lock file beside it; a crashed instance's stale lock is
// taken over).
#pragma once

#include <QObject>
#include <QTimer>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "session/session.h"

class QLockFile;

namespace voxplore::app {

class Autosave : public QObject {
  Q_OBJECT

 public:
  /// `snapshot` gives the session to save, or nothing when there is nothing to save (not
  /// modified, no volume); it runs on the UI thread.
  explicit Autosave(std::function<std::optional<Session>()> snapshot, QObject* parent = nullptr);
  ~Autosave() override;  ///< waits for the write and removal queued, then stops the thread

  /// The autosave file (in the application's data folder).
  static QString path();
  /// This instance owns the autosave file (another running instance may).
  bool owns() const { return owns_; }
  /// A session left by an instance that did not close normally is there to recover.
  bool hasRecovery() const;

  /// Saves the snapshot now if there is one and this instance owns the file: true when a
  /// write was queued (it completes on the autosave thread; `written` or `failed` follow).
  bool saveNow();
  /// Blocks until no write or removal is in flight or waiting (for tests).
  void waitForWrites();
  /// Drops a waiting write and queues the removal of the file behind the write in flight (a
  /// clean exit, or the session was saved); returns at once. Nothing when another instance owns
  /// the file.
  void discard();
  /// The thread that did the last write (default-constructed before the first).
  std::thread::id lastWriterThread() const;
  /// For tests: `hook` runs on the autosave thread before each write (to hold one in flight).
  void setBeforeWrite(std::function<void()> hook);

 signals:
  void written();
  /// One sentence: why the last write failed.
  void failed(const QString& message);

 private:
  void run();  ///< the autosave thread: removes or writes what is waiting, one at a time

  std::function<std::optional<Session>()> snapshot_;
  std::unique_ptr<QLockFile> lock_;
  bool owns_ = false;
  QTimer timer_;
  std::string path_;  ///< path(), fixed at construction

  mutable std::mutex mutex_;
  std::condition_variable wake_, idle_;
  std::optional<std::string> waiting_;  ///< the serialised session to write next
  bool removeWaiting_ = false;          ///< discard asked for the file to go
  bool busy_ = false;                   ///< a write or removal is in flight
  bool quit_ = false;
  std::thread::id lastWriter_;
  std::function<void()> beforeWrite_;
  std::thread thread_;
};

}  // namespace voxplore::app
