#include "raw_import_dialog.h"

#include <QComboBox>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLocale>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSpinBox>
#include <QVBoxLayout>
#include <limits>

#include "io/raw_import.h"

namespace voxplore::widgets {

namespace {
// The file types a raw file may hold, in the order of the type box.
constexpr FileType kTypes[] = {FileType::UInt8,   FileType::Int8,   FileType::Int16,
                               FileType::UInt16,  FileType::Int32,  FileType::UInt32,
                               FileType::Float32, FileType::Float64};
}  // namespace

RawImportDialog::RawImportDialog(const QString& path, const RawDescriptor& initial, QWidget* parent)
    : QDialog(parent), path_(path) {
  setObjectName("rawImportDialog");
  setWindowTitle(tr("Open raw volume"));
  try {
    fileBytes_ = fileSize(path.toStdString());
  } catch (const std::exception& e) {
    fileError_ = QString::fromStdString(e.what());
  }
  auto* intro = new QLabel(
      tr("%1 has no header that says how its voxels are laid out. Give the layout below; "
         "Voxplore remembers it for this file.")
          .arg(QFileInfo(path).fileName()),
      this);
  intro->setWordWrap(true);

  auto* dimsRow = new QHBoxLayout;
  for (int a = 0; a < 3; ++a) {
    dims_[a] = new QSpinBox(this);
    dims_[a]->setObjectName(QStringLiteral("dim%1").arg(a));
    dims_[a]->setRange(1, std::numeric_limits<int>::max());
    dims_[a]->setToolTip(tr("Voxels along %1").arg(QChar("xyz"[a])));
    dimsRow->addWidget(dims_[a], 1);
    if (a < 2) dimsRow->addWidget(new QLabel(QStringLiteral("\u00d7"), this));
  }
  type_ = new QComboBox(this);
  type_->setObjectName("type");
  for (const FileType t : kTypes) type_->addItem(fileTypeName(t));
  order_ = new QComboBox(this);
  order_->setObjectName("byteOrder");
  order_->addItems({tr("little endian (Intel, ARM)"), tr("big endian")});
  auto* spacingRow = new QHBoxLayout;
  for (int a = 0; a < 3; ++a) {
    spacing_[a] = new QDoubleSpinBox(this);
    spacing_[a]->setObjectName(QStringLiteral("spacing%1").arg(a));
    spacing_[a]->setDecimals(6);
    spacing_[a]->setRange(1e-6, 1e9);
    spacing_[a]->setToolTip(tr("Distance between voxel centres along %1").arg(QChar("xyz"[a])));
    spacingRow->addWidget(spacing_[a], 1);
  }
  header_ = new QDoubleSpinBox(this);
  header_->setObjectName("headerBytes");
  header_->setDecimals(0);
  header_->setRange(0, 1e15);
  header_->setSuffix(tr(" bytes"));
  header_->setToolTip(tr("Bytes at the start of the file before the first voxel"));

  auto* form = new QFormLayout;
  form->addRow(tr("Dimensions"), dimsRow);
  form->addRow(tr("Voxel type"), type_);
  form->addRow(tr("Byte order"), order_);
  form->addRow(tr("Spacing"), spacingRow);
  form->addRow(tr("Header to skip"), header_);

  sizes_ = new QLabel(this);
  sizes_->setObjectName("sizes");
  sizes_->setWordWrap(true);
  verdict_ = new QLabel(this);
  verdict_->setObjectName("verdict");
  verdict_->setWordWrap(true);
  commandLine_ = new QLabel(this);
  commandLine_->setObjectName("commandLine");
  commandLine_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  commandLine_->setWordWrap(true);

  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
  ok_ = buttons->button(QDialogButtonBox::Ok);
  ok_->setText(tr("Open"));
  connect(buttons, &QDialogButtonBox::accepted, this, [this] {
    if (acceptable()) accept();
  });
  connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);

  auto* layout = new QVBoxLayout(this);
  layout->addWidget(intro);
  layout->addLayout(form);
  layout->addWidget(sizes_);
  layout->addWidget(verdict_);
  layout->addWidget(commandLine_);
  layout->addWidget(buttons);

  setDescriptor(initial);
  for (QSpinBox* b : dims_) connect(b, &QSpinBox::valueChanged, this, [this] { check(); });
  for (QDoubleSpinBox* b : spacing_)
    connect(b, &QDoubleSpinBox::valueChanged, this, [this] { check(); });
  connect(header_, &QDoubleSpinBox::valueChanged, this, [this] { check(); });
  connect(type_, &QComboBox::currentIndexChanged, this, [this] { check(); });
  connect(order_, &QComboBox::currentIndexChanged, this, [this] { check(); });
}

void RawImportDialog::setDescriptor(const RawDescriptor& d) {
  std::vector<QSignalBlocker> blockers;
  for (QWidget* w : findChildren<QWidget*>()) blockers.emplace_back(w);
  for (int a = 0; a < 3; ++a) {
    dims_[a]->setValue(
        int(std::clamp<std::int64_t>(d.dims[std::size_t(a)], 1, std::numeric_limits<int>::max())));
    spacing_[a]->setValue(d.spacing[a]);
  }
  for (int i = 0; i < int(std::size(kTypes)); ++i)
    if (kTypes[i] == d.type) type_->setCurrentIndex(i);
  order_->setCurrentIndex(d.bigEndian ? 1 : 0);
  header_->setValue(double(d.headerBytes));
  blockers.clear();
  check();
}

RawDescriptor RawImportDialog::descriptor() const {
  RawDescriptor d;
  for (int a = 0; a < 3; ++a) {
    d.dims[std::size_t(a)] = dims_[a]->value();
    d.spacing[a] = spacing_[a]->value();
  }
  d.type = kTypes[std::max(0, type_->currentIndex())];
  d.bigEndian = fileTypeSize(d.type) > 1 && order_->currentIndex() == 1;
  d.headerBytes = std::uint64_t(header_->value());
  return d;
}

QString RawImportDialog::checkText() const {
  return sizes_->text() + "\n" + verdict_->text();
}

bool RawImportDialog::acceptable() const {
  return ok_->isEnabled();
}

void RawImportDialog::check() {
  const RawDescriptor d = descriptor();
  order_->setEnabled(fileTypeSize(d.type) > 1);
  const QLocale locale;
  commandLine_->setText(
      tr("On the command line: --raw %1").arg(QString::fromStdString(rawDescriptorText(d))) +
      (d.headerBytes ? tr(" (after a %1-byte header)").arg(d.headerBytes) : QString()));
  if (!fileError_.isEmpty()) {
    sizes_->clear();
    verdict_->setText(fileError_);
    verdict_->setStyleSheet("color: #c0392b");
    ok_->setEnabled(false);
    return;
  }
  const RawSizeCheck c = checkRawSize(d, fileBytes_);
  sizes_->setText(c.dataBytes
                      ? tr("Expected: %1 bytes (header %2 + %3 x %4 x %5 voxels x %6 bytes); the "
                           "file has %7 bytes.")
                            .arg(locale.toString(qulonglong(c.neededBytes)))
                            .arg(locale.toString(qulonglong(d.headerBytes)))
                            .arg(d.dims[0])
                            .arg(d.dims[1])
                            .arg(d.dims[2])
                            .arg(fileTypeSize(d.type))
                            .arg(locale.toString(qulonglong(fileBytes_)))
                      : tr("The file has %1 bytes.").arg(locale.toString(qulonglong(fileBytes_))));
  if (c.message.empty()) {
    verdict_->setText(tr("The sizes match."));
    verdict_->setStyleSheet({});
  } else {
    verdict_->setText(QString::fromStdString(c.message));
    verdict_->setStyleSheet(c.fits ? QString() : QStringLiteral("color: #c0392b"));
  }
  ok_->setEnabled(c.fits);
}

}  // namespace voxplore::widgets
