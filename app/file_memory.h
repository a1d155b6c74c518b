// What the desktop application remembers about files between runs (QSettings): the recent
// files (canonical paths, each once, the most recent first), the layout given to each raw file,
// and the folder of the last file opened.
#pragma once

#include <QString>
#include <QStringList>
#include <optional>

#include "io/raw.h"

namespace voxplore::app {

/// The path as the recent files and the raw layouts key it: absolute, links and "." resolved
/// (when the file exists); the built-in sample's name unchanged.
QString canonicalPath(const QString& path);

/// The recent files, the most recent first, each once (older lists are cleaned on reading).
QStringList recentFiles();
/// Puts `path` first in the recent files (at most 10) and returns the list.
QStringList addRecentFile(const QString& path);

/// The layout last used for a raw file, if any.
std::optional<RawDescriptor> rememberedRawLayout(const QString& path);
/// Remembers the layout of a raw file (the 100 most recent files are kept).
void rememberRawLayout(const QString& path, const RawDescriptor& layout);

/// The folder of the last file opened, or empty.
QString lastFolder();
void setLastFolder(const QString& folder);

}  // namespace voxplore::app
