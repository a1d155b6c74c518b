#include "help.h"

#include <QAction>
#include <QDialog>
#include <QDialogButtonBox>
#include <QKeySequence>
#include <QMenu>
#include <QMenuBar>
#include <QTextBrowser>
#include <QVBoxLayout>

#include "render_view.h"
#include "tf_editor.h"

namespace voxplore::app {

namespace {

QString plain(QString text) {
  text.remove('&');
  if (text.endsWith("...")) text.chop(3);
  return text;
}

void addMenu(QList<ShortcutRow>& rows, const QMenu* menu, const QString& area) {
  for (const QAction* a : menu->actions()) {
    if (a->menu()) {
      addMenu(rows, a->menu(), area);
      continue;
    }
    QStringList keys;
    for (const QKeySequence& k : a->shortcuts()) keys << k.toString(QKeySequence::NativeText);
    if (!keys.isEmpty()) rows.push_back({area, keys.join(", "), plain(a->text())});
  }
}

/// A dialog of one text page, deleted when closed.
void showPage(QWidget* parent, const char* name, const QString& title, const QString& html,
              QSize size) {
  auto* dialog = new QDialog(parent);
  dialog->setObjectName(name);
  dialog->setAttribute(Qt::WA_DeleteOnClose);
  dialog->setWindowTitle(title);
  auto* text = new QTextBrowser(dialog);
  text->setObjectName("text");
  text->setOpenExternalLinks(false);
  text->setHtml(html);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Close, dialog);
  QObject::connect(buttons, &QDialogButtonBox::rejected, dialog, &QDialog::close);
  auto* layout = new QVBoxLayout(dialog);
  layout->addWidget(text);
  layout->addWidget(buttons);
  dialog->resize(size);
  dialog->show();
}

}  // namespace

QList<ShortcutRow> shortcutRows(const QMenuBar* menus) {
  QList<ShortcutRow> rows;
  for (const QAction* a : menus->actions())
    if (a->menu()) addMenu(rows, a->menu(), plain(a->text()));
  const QString view = QObject::tr("Render view"), tf = QObject::tr("Transfer function");
  for (const widgets::Binding& b : widgets::RenderView::bindings())
    rows.push_back({view, b.input, b.action});
  for (const widgets::Binding& b : widgets::TransferFunctionEditor::bindings())
    rows.push_back({tf, b.input, b.action});
  return rows;
}

void showShortcuts(QWidget* parent, const QMenuBar* menus) {
  QString html = "<table cellspacing='0' cellpadding='3'>";
  QString area;
  for (const ShortcutRow& r : shortcutRows(menus)) {
    if (r.area != area) {
      area = r.area;
      html +=
          QStringLiteral("<tr><td colspan='2'><br><b>%1</b></td></tr>").arg(area.toHtmlEscaped());
    }
    html += QStringLiteral("<tr><td><tt>%1</tt>&nbsp;&nbsp;</td><td>%2</td></tr>")
                .arg(r.input.toHtmlEscaped(), r.action.toHtmlEscaped());
  }
  html += "</table>";
  html += QObject::tr(
      "<p>The render view's keys work while the view has the keyboard focus (click it); the "
      "transfer-function editor's while the editor has it.</p>");
  showPage(parent, "shortcutsDialog", QObject::tr("Keyboard shortcuts"), html, QSize(520, 560));
}

void showUserGuide(QWidget* parent) {
  const QString html = QObject::tr(R"(
<h3>Opening data</h3>
<p>File &gt; Open (Ctrl+O) opens a volume (NRRD, NIfTI-1, HDF5, NetCDF, TIFF stacks, MetaImage, raw) or
a saved session (<tt>.voxplore</tt>). You can also double-click a file in the <b>Datasets</b>
panel, pick one of its recent files, or drop a file on the window. Loading runs in the background
with a progress bar and a Cancel button; the status bar then shows the volume's size and type and
what the reader noted (a conversion, replaced NaN voxels). A file that cannot be read is
named in one sentence and the current volume stays. When the session has unsaved changes you are asked first whether to save
them.</p>
<h3>Raw files</h3>
<p>A file without a header (<tt>.raw</tt>, <tt>.dat</tt>, ...) opens the <b>Open raw volume</b>
dialog: dimensions, voxel type, byte order, spacing and the bytes of any header to skip. It is
filled in from the file name when the name says the layout
(<tt>cranium_256x256x108_int16.raw</tt>, <tt>vol_512x512x300_uint16_be.raw</tt>) and checked
against the file's size as you type; Open stays disabled, with the reason, while the file is too
small. Voxplore remembers the layout for the file. On the command line:
<tt>voxplore FILE.raw --raw 256x256x108:int16le:0.957,0.957,1.5</tt>.</p>
<h3>Transfer function</h3>
<p>The bottom panel maps data values to colour and opacity over the volume's histogram. Drag
the points of the opacity curve, double-click to add one, right-click or Delete to remove it;
the colour bar below works the same way (double-click picks a colour). Presets, a global opacity
scale, a zoom onto a range of values, undo and redo (Ctrl+Z, Ctrl+Shift+Z) and JSON files are in
the panel's toolbar. The view re-renders while you drag.</p>
<h3>Lighting, render settings and cutting</h3>
<p><b>Lighting</b> switches shading off, to diffuse or to Phong, with its coefficients and a
headlight or a fixed light. <b>Render settings</b> choose the render mode (DVR, or the maximum,
minimum or average value along each ray), the quality preset (<tt>default</tt>
is within 1/255 of the converged reference) or its step, early termination and pre-integration,
and a time budget, pause and threads. <b>Cutting</b> crops the volume to a box (a low and a high
slider per axis; Reset shows it whole) and adds up to six clip planes: Clip here cuts away the
half of the volume in front of the view's centre; a plane's slider moves it, Flip keeps the
other half, Enabled turns it off and on. While the Cutting panel is in front, the view draws the
crop box with a handle on each face: drag a handle to move that face. The three panels share the right dock as tabs; the View
menu shows or hides every panel.</p>
<h3>The view</h3>
<p>Left drag orbits, middle or Shift + left drag pans, the wheel zooms, R resets the camera, F
refits it to the volume keeping its direction, and O shows or hides the overlay (time per frame,
pass, a converged mark, a scale bar in the volume's unit, the axes, the colour legend). View &gt;
Standard Views look along an axis (Ctrl+1 to Ctrl+6); View &gt; Colour Legend shows or hides the
transfer function's colour bar. The image arrives coarse to fine and reaches full quality
shortly after you stop moving.</p>
<p>The right of the status bar shows what is under the cursor: the world position, voxel and
value of the point the pixel shows (in DVR where the ray's opacity reaches one half, in MIP and
MinIP its maximum or minimum; the average shows the mean only), or — off the volume.</p>
<p>View &gt; 3D and Slices shows the x, y and z slices beside the 3D view (View &gt; One Slice
Large: the z slice large); the camera and transfer function stay. In a slice the wheel (or Page
Up and Page Down) steps one slice, a left click moves the crosshair the other slices follow, a
right drag changes the window (horizontal) and level (vertical), and the status bar shows the
voxel under the cursor. View &gt; Large Slice (or a slice's right-click menu) chooses the large
slice; a right click also switches a slice between grey and the transfer function's colours
(View &gt; Slices in Transfer Function Colours does all three). View &gt; Slice Planes in 3D
outlines the slice planes and the crosshair point in the 3D view, or with Opaque Slices draws the
three slices into its image as opaque planes in their own colours and window/level (saved in
sessions), which follow the slices as they move.</p>
<h3>Measuring</h3>
<p>Tools &gt; Measure (M) makes rulers: click two points on a slice, or in the 3D view (the
point the pixel shows, as the status bar's probe; a click on nothing is ignored). The length is
shown in the volume's unit; Esc cancels a half-made ruler, and the Rulers panel lists the
rulers and deletes them. Rulers are saved with the session and do not change the image.</p>
<h3>Time series</h3>
<p>A numbered file (<tt>step_0000.nrrd</tt>, <tt>t001.nii.gz</tt>, ...) opens with the other
numbered files of its name and extension beside it as one series, as in ParaView; so do a
folder of them and a 4D NRRD or NIfTI file. The time bar below the view then shows the step:
drag its slider, or press play with a frame rate. Each step loads and builds its BVH in the
background while the step before stays on screen; while playing the next step is read ahead
when memory allows. The session keeps the step.</p>
<h3>Sessions</h3>
<p>File &gt; Save Session (Ctrl+S) writes the whole scene (volume, transfer function, camera,
lighting, settings) to a <tt>.voxplore</tt> file; reopening it in a view of the same size shows
the identical image. While a session has unsaved changes it is saved every minute to an autosave
file, which is offered back if Voxplore did not close normally.</p>
<h3>Screenshots</h3>
<p>File &gt; Export Screenshot (Ctrl+E) renders the scene off-screen at full quality at any size
up to 8192 x 8192 and writes PNG, TIFF or EXR, with the scene in the file's metadata; the
pixels are those of <tt>voxplore render --session</tt>.</p>
<p>File &gt; Export Animation renders a turntable (N frames turning once about the view's up
axis) to numbered images, with Cancel, and an MP4 when ffmpeg is installed.</p>
)");
  showPage(parent, "userGuide", QObject::tr("Voxplore user guide"), html, QSize(620, 640));
}

}  // namespace voxplore::app
