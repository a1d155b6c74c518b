// The widgets on their own: the transfer-function editor and its toolbar, the raw import
// dialog, the render view's keys.
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QKeySequence>
#include <QLabel>
#include <QMap>
#include <QPushButton>
#include <QSpinBox>
#include <QTemporaryDir>

#include "dataset_browser.h"
#include "gui_test_util.h"
#include "gui_tests.h"
#include "io/nrrd.h"
#include "io/raw_import.h"
#include "procedural/procedural.h"
#include "raw_import_dialog.h"
#include "tf_editor.h"
#include "tf_toolbar.h"

using namespace voxplore;

namespace {

Histogram flatHistogram(double lo, double hi) {
  Histogram h;
  h.lo = lo;
  h.hi = hi;
  h.counts.assign(50, 10);
  return h;
}

/// Shows the editor over a flat histogram of 0 to 100 with `tf` (no edit to undo); false when it
/// does not show.
bool showEditor(widgets::TransferFunctionEditor& ed, const TransferFunction& tf) {
  ed.resize(400, 200);
  ed.show();
  if (!QTest::qWaitForWindowExposed(&ed)) return false;
  ed.setHistogram(flatHistogram(0, 100));
  ed.setTransferFunction(tf, true);
  return true;
}

void writeFile(const QString& path, qint64 bytes) {
  QFile f(path);
  QVERIFY(f.open(QIODevice::WriteOnly));
  QVERIFY(f.write(QByteArray(bytes, '\1')) == bytes);
}

/// Moves the combo box to item `index` as a user does with the arrow keys (each step chooses
/// the item it reaches, as it does for a user).
void chooseWithKeys(QComboBox* box, int index) {
  box->setFocus();
  for (int guard = 0; box->currentIndex() != index && guard < box->count(); ++guard) {
    const int from = box->currentIndex();
    QTest::keyClick(box, index > from ? Qt::Key_Down : Qt::Key_Up);
    if (box->currentIndex() == from) return;  // the box keeps it (the "custom" item snaps back)
  }
}

}  // namespace

class WidgetTests : public QObject {
  Q_OBJECT

 private slots:
  void init() { test::failOnWarnings(); }

  void tfEditorAddDragRemoveUndo() {
    widgets::TransferFunctionEditor ed;
    TransferFunction tf;
    tf.opacity = {{0, 0}, {100, 1}};
    tf.color = {{0, {0, 0, 0}}, {100, {1, 1, 1}}};
    QVERIFY(showEditor(ed, tf));
    QVERIFY(!ed.canUndo());
    QSignalSpy changed(&ed, &widgets::TransferFunctionEditor::transferFunctionChanged);

    // Double-click in the curve area adds a point there.
    const QPoint at = ed.toWidget(50, 0.8).toPoint();
    QTest::mouseDClick(&ed, Qt::LeftButton, Qt::NoModifier, at);
    QCOMPARE(ed.transferFunction().opacity.size(), std::size_t(3));
    QCOMPARE(ed.selectedOpacityPoint(), 1);
    QVERIFY(std::abs(ed.transferFunction().opacity[1].value - 50) < 1.0);
    QVERIFY(std::abs(ed.transferFunction().opacity[1].opacity - 0.8) < 0.02);

    // Dragging moves it, announcing "dragging" changes, then one undo step on release.
    const int before = int(changed.count());
    const QPoint to = ed.toWidget(30, 0.4).toPoint();
    test::drag(&ed, Qt::LeftButton, Qt::NoModifier, at, to, 1);
    QVERIFY(changed.count() >= before + 2);
    QVERIFY(changed.at(before).at(1).toBool());  // while dragging
    QVERIFY(!changed.last().at(1).toBool());     // released
    QVERIFY(std::abs(ed.transferFunction().opacity[1].value - 30) < 1.0);
    QVERIFY(std::abs(ed.transferFunction().opacity[1].opacity - 0.4) < 0.02);

    // Delete removes the selection; undo brings back each step in turn; redo repeats.
    QTest::keyClick(&ed, Qt::Key_Delete);
    QCOMPARE(ed.transferFunction().opacity.size(), std::size_t(2));
    ed.undo();
    QCOMPARE(ed.transferFunction().opacity.size(), std::size_t(3));
    QVERIFY(std::abs(ed.transferFunction().opacity[1].value - 30) < 1.0);
    ed.undo();
    QVERIFY(std::abs(ed.transferFunction().opacity[1].value - 50) < 1.0);
    ed.undo();
    QVERIFY(ed.transferFunction() == tf);
    QVERIFY(!ed.canUndo());
    ed.redo();
    QCOMPARE(ed.transferFunction().opacity.size(), std::size_t(3));

    // Right-click removes a point; a global opacity scale is one undoable edit.
    QTest::mouseClick(&ed, Qt::RightButton, Qt::NoModifier, ed.toWidget(100, 1).toPoint());
    QCOMPARE(ed.transferFunction().opacity.size(), std::size_t(2));
    const double top = ed.transferFunction().opacity.back().opacity;
    ed.scaleOpacity(0.5);
    QCOMPARE(ed.transferFunction().opacity.back().opacity, 0.5 * top);
    ed.undo();
    QCOMPARE(ed.transferFunction().opacity.back().opacity, top);
    // Zooming changes the mapping, not the TF.
    ed.setZoom(20, 40);
    QCOMPARE(ed.valueAt(ed.toWidget(25, 0).x()), 25.0);
    QCOMPARE(ed.transferFunction().opacity.size(), std::size_t(2));
  }

  // The editor's keys come from the table the help lists: every key listed changes the
  // transfer function, and no key that is not listed does (undo and redo included).
  void tfEditorKeysComeFromItsBindingTable() {
    QMap<QKeySequence, QString> listed;  // key -> what the help says it does
    for (const widgets::Binding& b : widgets::TransferFunctionEditor::bindings())
      for (const QString& part : b.input.split(", ")) {
        const QKeySequence k = QKeySequence::fromString(part, QKeySequence::NativeText);
        if (k.count() == 1 && k.toString(QKeySequence::NativeText) == part) listed[k] = b.action;
      }
    QVERIFY(listed.size() >= 4);
    QList<QKeySequence> candidates = listed.keys();
    for (Qt::Key key : {Qt::Key_Delete, Qt::Key_Backspace, Qt::Key_Up, Qt::Key_Down, Qt::Key_Left,
                        Qt::Key_Right, Qt::Key_PageUp, Qt::Key_PageDown, Qt::Key_Home, Qt::Key_End,
                        Qt::Key_Plus, Qt::Key_Minus, Qt::Key_Insert, Qt::Key_Space, Qt::Key_Return,
                        Qt::Key_Escape, Qt::Key_A, Qt::Key_Z, Qt::Key_Y})
      for (Qt::KeyboardModifiers m :
           {Qt::KeyboardModifiers(), Qt::KeyboardModifiers(Qt::ShiftModifier),
            Qt::KeyboardModifiers(Qt::ControlModifier),
            Qt::KeyboardModifiers(Qt::ControlModifier | Qt::ShiftModifier)})
        candidates << QKeySequence(QKeyCombination(m, key));
    candidates << QKeySequence::keyBindings(QKeySequence::Undo)
               << QKeySequence::keyBindings(QKeySequence::Redo);
    for (const QKeySequence& k : candidates) {
      // A point selected, an edit to undo and one to redo.
      widgets::TransferFunctionEditor ed;
      TransferFunction tf;
      tf.opacity = {{0, 0}, {50, 0.5}, {100, 1}};
      tf.color = {{0, {0, 0, 0}}, {100, {1, 1, 1}}};
      QVERIFY(showEditor(ed, tf));
      ed.scaleOpacity(0.8);
      ed.scaleOpacity(0.5);
      ed.undo();
      const auto p = ed.transferFunction().opacity[1];
      QTest::mouseClick(&ed, Qt::LeftButton, Qt::NoModifier,
                        ed.toWidget(p.value, p.opacity).toPoint());
      QCOMPARE(ed.selectedOpacityPoint(), 1);
      const TransferFunction before = ed.transferFunction();
      QTest::keyClick(&ed, k[0].key(), k[0].keyboardModifiers());
      const bool changed = !(ed.transferFunction() == before);
      const QString name = k.toString(QKeySequence::NativeText);
      if (listed.contains(k))
        QVERIFY2(changed, qPrintable(name + " is listed (" + listed[k] + ") but does nothing"));
      else
        QVERIFY2(!changed, qPrintable(name + " edits the transfer function but is not listed"));
    }
  }

  void presetBoxShowsTheActivePresetOrCustom() {
    widgets::TransferFunctionEditor ed;
    widgets::TransferFunctionToolbar bar(&ed);
    bar.setHistogram(flatHistogram(0, 255));
    ed.setTransferFunction(preset("grayscale", 0, 255), true);
    bar.show();
    QVERIFY(QTest::qWaitForWindowExposed(&bar));
    QCOMPARE(bar.activePreset(), QString("grayscale"));
    // Choosing a preset as the user does, with the keyboard, keeps it shown (it used to snap
    // back).
    QComboBox* box = bar.presetBox();
    const int viridis = box->findText("viridis");
    QVERIFY(viridis >= 0);
    chooseWithKeys(box, viridis);
    QCOMPARE(box->currentIndex(), viridis);
    QCOMPARE(bar.activePreset(), QString("viridis"));
    QVERIFY(ed.transferFunction().opacity == preset("viridis", 0, 255).opacity);
    // An edit makes it custom; undoing the edit brings the preset back.
    ed.scaleOpacity(0.5);
    QCOMPARE(bar.activePreset(), widgets::TransferFunctionToolbar::customName());
    ed.undo();
    QCOMPARE(bar.activePreset(), QString("viridis"));
    // The presets are those of the data range: the same preset for another range is custom.
    bar.setHistogram(flatHistogram(0, 1000));
    QCOMPARE(bar.activePreset(), widgets::TransferFunctionToolbar::customName());
    // Choosing "custom" (the last item) changes nothing: the preset before it stays shown.
    const int custom = box->count() - 1;
    chooseWithKeys(box, custom - 1);
    const QString last = box->itemText(custom - 1);
    QCOMPARE(bar.activePreset(), last);
    const TransferFunction before = ed.transferFunction();
    QVERIFY(before.opacity == preset(last.toStdString(), 0, 1000).opacity);
    chooseWithKeys(box, custom);
    QVERIFY(ed.transferFunction() == before);
    QCOMPARE(bar.activePreset(), last);
  }

  void toolbarEditsTheSelectedPointAndFitsANarrowDock() {
    widgets::TransferFunctionEditor ed;
    widgets::TransferFunctionToolbar bar(&ed);
    bar.setHistogram(flatHistogram(-1000, 3000));
    ed.setTransferFunction(preset("ct-bone", -1000, 3000), true);
    ed.resize(500, 200);
    ed.show();
    QVERIFY(QTest::qWaitForWindowExposed(&ed));
    const auto p = ed.transferFunction().opacity[1];
    QTest::mouseClick(&ed, Qt::LeftButton, Qt::NoModifier,
                      ed.toWidget(p.value, p.opacity).toPoint());
    QCOMPARE(ed.selectedOpacityPoint(), 1);
    auto* opacity = bar.findChild<QDoubleSpinBox*>("pointOpacity");
    QVERIFY(opacity && opacity->isEnabled());
    opacity->setValue(0.25);
    QCOMPARE(ed.transferFunction().opacity[1].opacity, 0.25);
    QCOMPARE(ed.transferFunction().opacity[1].value, p.value);  // kept exactly
    // Its two rows fit a 640-pixel dock (the value boxes do not size for their huge range).
    QVERIFY2(bar.minimumSizeHint().width() <= 640,
             qPrintable(QString::number(bar.minimumSizeHint().width())));
  }

  void rawDialogChecksTheLayoutAgainstTheFileLive() {
    QTemporaryDir dir;
    const QString path = dir.filePath("cranium_64x48x10_int16.raw");
    const qint64 data = 64 * 48 * 10 * 2;
    writeFile(path, data);
    widgets::RawImportDialog d(path, suggestRawLayout(path.toStdString(), std::uint64_t(data)));
    d.show();
    // Filled in from the name, and it fits.
    QCOMPARE(d.dimBox(0)->value(), 64);
    QCOMPARE(d.dimBox(1)->value(), 48);
    QCOMPARE(d.dimBox(2)->value(), 10);
    QCOMPARE(d.typeBox()->currentText(), QString("int16"));
    QVERIFY(d.acceptable());
    QVERIFY2(d.checkText().contains(QLocale().toString(qulonglong(data))) &&
                 d.checkText().contains("match"),
             qPrintable(d.checkText()));
    // Typing a larger dimension disables Open with the reason in one sentence.
    d.dimBox(2)->setValue(11);
    QVERIFY(!d.acceptable());
    QVERIFY(!d.okButton()->isEnabled());
    const QString reason = d.findChild<QLabel*>("verdict")->text();
    QVERIFY2(reason.contains("fewer than") && reason.contains("64 x 48 x 11 int16"),
             qPrintable(reason));
    QCOMPARE(reason.count('.'), 1);  // one sentence
    // So does a header that leaves too little room; float32 needs twice the bytes.
    d.dimBox(2)->setValue(10);
    QVERIFY(d.acceptable());
    d.headerBox()->setValue(1);
    QVERIFY(!d.acceptable());
    d.headerBox()->setValue(0);
    d.typeBox()->setCurrentText("float32");
    QVERIFY(!d.acceptable());
    // A smaller layout is allowed, with a note on the extra bytes.
    d.typeBox()->setCurrentText("uint8");
    QVERIFY(d.acceptable());
    QVERIFY2(d.checkText().contains("30,720 bytes more"), qPrintable(d.checkText()));
    QVERIFY(!d.byteOrderBox()->isEnabled());  // a byte has no order
    d.typeBox()->setCurrentText("uint16");
    QVERIFY(d.byteOrderBox()->isEnabled());
    d.byteOrderBox()->setCurrentIndex(1);
    d.spacingBox(2)->setValue(1.5);
    const RawDescriptor r = d.descriptor();
    QCOMPARE(r.dims, (Dims{64, 48, 10}));
    QCOMPARE(r.type, FileType::UInt16);
    QVERIFY(r.bigEndian);
    QCOMPARE(r.spacing.z, 1.5);
    QVERIFY2(
        d.findChild<QLabel*>("commandLine")->text().contains("--raw 64x48x10:uint16be:1,1,1.5"),
        qPrintable(d.findChild<QLabel*>("commandLine")->text()));
  }

  void rawDialogGuessesAHeaderInALargerFile() {
    QTemporaryDir dir;
    const QString path = dir.filePath("vol_32x32x8_uint16_be.raw");
    const qint64 data = 32 * 32 * 8 * 2;
    writeFile(path, data + 512);
    widgets::RawImportDialog d(path,
                               suggestRawLayout(path.toStdString(), std::uint64_t(data + 512)));
    QCOMPARE(d.headerBox()->value(), 512.0);
    QCOMPARE(d.byteOrderBox()->currentIndex(), 1);
    QVERIFY(d.acceptable());
    QVERIFY2(d.checkText().contains("match"), qPrintable(d.checkText()));
    // A file that is gone cannot be opened, with its name in the reason.
    widgets::RawImportDialog gone(dir.filePath("gone.raw"), RawDescriptor{});
    QVERIFY(!gone.acceptable());
    QVERIFY2(gone.checkText().contains("gone.raw"), qPrintable(gone.checkText()));
  }

  // The browser reads a file's header on its own thread: with Qt's global pool held up (by
  // other slow work; Qt's raster painting waits for that pool too) the header still shows.
  void datasetBrowserNeverWaitsForTheSharedThreadPool() {
    QTemporaryDir dir;
    const QString nrrd = dir.filePath("small.nrrd");
    writeNrrd(generateVolume(ProceduralKind::Sphere, {12, 10, 8}, VoxelType::UInt8),
              nrrd.toStdString());
    test::GlobalPoolHeld held;
    QVERIFY(held.holding());
    widgets::DatasetBrowser b;  // not shown: painting would wait for the pool
    QSignalSpy shown(&b, &widgets::DatasetBrowser::infoShown);
    b.select(nrrd);
    QTRY_VERIFY_WITH_TIMEOUT(shown.count() == 1, 30000);
    QVERIFY2(b.infoText().contains("12 x 10 x 8"), qPrintable(b.infoText()));
  }

  void viewKeysComeFromItsBindingTable() {
    widgets::RenderView view;
    view.resize(200, 150);
    view.show();
    QVERIFY(QTest::qWaitForWindowExposed(&view));
    QSignalSpy reset(&view, &widgets::RenderView::resetRequested);
    QSignalSpy fit(&view, &widgets::RenderView::fitRequested);
    QSignalSpy overlay(&view, &widgets::RenderView::overlayToggled);
    for (const widgets::Binding& b : widgets::RenderView::bindings()) {
      const QKeySequence k(b.input);
      if (k.count() != 1 || b.input.size() != 1) continue;  // gestures
      QTest::keyClick(&view, Qt::Key(k[0].key()));
    }
    QCOMPARE(reset.count(), 1);
    QCOMPARE(fit.count(), 1);
    QCOMPARE(overlay.count(), 1);
    QVERIFY(!view.overlayVisible());
    // Ctrl+R is not R.
    QTest::keyClick(&view, Qt::Key_R, Qt::ControlModifier);
    QCOMPARE(reset.count(), 1);
  }
};

std::unique_ptr<QObject> voxplore::test::makeWidgetTests() {
  return std::make_unique<WidgetTests>();
}

#include "gui_widgets_test.moc"
