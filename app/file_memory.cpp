#include "file_memory.h"

#include <QFileInfo>
#include <QSettings>
#include <QVariantMap>

#include "io/raw_import.h"
#include "io/volume_io.h"

namespace voxplore::app {

namespace {
constexpr int kRecentFiles = 10;
constexpr int kRawLayouts = 100;
}  // namespace

QString canonicalPath(const QString& path) {
  if (path == kBuiltinSamplePath) return path;
  const QFileInfo fi(path);
  const QString canonical = fi.canonicalFilePath();
  return canonical.isEmpty() ? fi.absoluteFilePath() : canonical;
}

QStringList recentFiles() {
  QStringList out;
  for (const QString& f : QSettings().value("recentFiles").toStringList()) {
    const QString c = canonicalPath(f);
    if (!out.contains(c)) out << c;
  }
  return out;
}

QStringList addRecentFile(const QString& path) {
  QStringList recent = recentFiles();
  const QString c = canonicalPath(path);
  recent.removeAll(c);
  recent.prepend(c);
  while (recent.size() > kRecentFiles) recent.removeLast();
  QSettings().setValue("recentFiles", recent);
  return recent;
}

std::optional<RawDescriptor> rememberedRawLayout(const QString& path) {
  const QString key = canonicalPath(path);
  for (const QVariant& v : QSettings().value("rawLayouts").toList()) {
    const QVariantMap m = v.toMap();
    if (m.value("path").toString() != key) continue;
    try {
      RawDescriptor d = parseRawDescriptor(m.value("layout").toString().toStdString());
      d.headerBytes = m.value("headerBytes").toULongLong();
      return d;
    } catch (const std::exception&) {
      return std::nullopt;  // an entry this version cannot read is ignored
    }
  }
  return std::nullopt;
}

void rememberRawLayout(const QString& path, const RawDescriptor& layout) {
  const QString key = canonicalPath(path);
  QVariantList kept;
  kept << QVariantMap{{"path", key},
                      {"layout", QString::fromStdString(rawDescriptorText(layout))},
                      {"headerBytes", qulonglong(layout.headerBytes)}};
  QSettings settings;
  for (const QVariant& v : settings.value("rawLayouts").toList())
    if (v.toMap().value("path").toString() != key && kept.size() < kRawLayouts) kept << v;
  settings.setValue("rawLayouts", kept);
}

QString lastFolder() {
  return QSettings().value("lastFolder").toString();
}

void setLastFolder(const QString& folder) {
  QSettings().setValue("lastFolder", folder);
}

}  // namespace voxplore::app
