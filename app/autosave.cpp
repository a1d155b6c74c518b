#include "autosave.h"

#include <QDir>
#include <QFileInfo>
#include <QLockFile>
#include <QMetaObject>
#include <QStandardPaths>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "io/file_util.h"

namespace voxplore::app {

Autosave::Autosave(std::function<std::optional<Session>()> snapshot, QObject* parent)
    : QObject(parent), snapshot_(std::move(snapshot)), path_(path().toStdString()) {
  lock_ = std::make_unique<QLockFile>(path() + ".lock");
  lock_->setStaleLockTime(0);  // only a live process keeps its lock
  owns_ = lock_->tryLock(0);
  timer_.setInterval(60000);
  connect(&timer_, &QTimer::timeout, this, [this] { saveNow(); });
  timer_.start();
  thread_ = std::thread([this] { run(); });
}

Autosave::~Autosave() {
  {
    std::lock_guard lk(mutex_);
    quit_ = true;  // a session waiting is still written: it is the newest work
  }
  wake_.notify_all();
  thread_.join();
}

QString Autosave::path() {
  const QString dir = QStandardPaths::writableLocation(QStandardPaths::AppDataLocation);
  QDir().mkpath(dir);
  return dir + "/autosave.voxplore";
}

bool Autosave::hasRecovery() const {
  return owns_ && QFileInfo::exists(QString::fromStdString(path_));
}

bool Autosave::saveNow() {
  if (!owns_) return false;  // another running instance owns the autosave file
  const std::optional<Session> s = snapshot_();
  if (!s) return false;
  std::string bytes = toJson(*s).dump(2) + "\n";  // as saveSession writes it
  {
    std::lock_guard lk(mutex_);
    waiting_ = std::move(bytes);  // replaces an older session not yet written
  }
  wake_.notify_all();
  return true;
}

void Autosave::waitForWrites() {
  std::unique_lock lk(mutex_);
  idle_.wait(lk, [&] { return !busy_ && !waiting_ && !removeWaiting_; });
}

void Autosave::discard() {
  if (!owns_) return;
  {
    std::lock_guard lk(mutex_);
    waiting_.reset();
    removeWaiting_ = true;
  }
  wake_.notify_all();
}

std::thread::id Autosave::lastWriterThread() const {
  std::lock_guard lk(mutex_);
  return lastWriter_;
}

void Autosave::setBeforeWrite(std::function<void()> hook) {
  std::lock_guard lk(mutex_);
  beforeWrite_ = std::move(hook);
}

void Autosave::run() {
  std::unique_lock lk(mutex_);
  for (;;) {
    wake_.wait(lk, [&] { return quit_ || waiting_ || removeWaiting_; });
    if (removeWaiting_) {
      // Before any session waiting: discard dropped those queued before it, so one waiting now
      // came after it and must outlive the removal.
      removeWaiting_ = false;
      busy_ = true;
      lk.unlock();
      std::error_code ignored;  // best effort, like the write: nothing to recover is the aim
      std::filesystem::remove(path_, ignored);
      lk.lock();
      busy_ = false;
      idle_.notify_all();
      continue;
    }
    if (!waiting_) return;  // quitting, nothing left to do
    const std::string bytes = std::move(*waiting_);
    waiting_.reset();
    busy_ = true;
    lastWriter_ = std::this_thread::get_id();
    const std::function<void()> beforeWrite = beforeWrite_;
    lk.unlock();
    if (beforeWrite) beforeWrite();
    QString error;
    try {
      writeFileAtomic(path_, bytes);  // temporary file, fsync, rename
    } catch (const std::exception& e) {
      error = QString::fromStdString(e.what());
    }
    // Reported on the UI thread (dropped if this object is gone by then).
    QMetaObject::invokeMethod(
        this,
        [this, error] {
          if (error.isEmpty())
            emit written();
          else
            emit failed(error);
        },
        Qt::QueuedConnection);
    lk.lock();
    busy_ = false;
    idle_.notify_all();
  }
}

}  // namespace voxplore::app
