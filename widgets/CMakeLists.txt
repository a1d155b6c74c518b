# Qt6 Widgets of the desktop application: render view, slice view, transfer-function editor, lighting,
# render-settings and cutting panels, dataset browser. The renderer below them never includes Qt.
add_library(voxplore_widgets STATIC
  display.cpp
  render_view.cpp
  render_view_crop.cpp
  crop_handles.cpp
  slice_view.cpp
  annotations.cpp
  view_annotations.cpp
  ruler_panel.cpp
  tf_editor.cpp
  tf_toolbar.cpp
  raw_import_dialog.cpp
  lighting_panel.cpp
  settings_panel.cpp
  cutting_panel.cpp
  legend.cpp
  dataset_browser.cpp
  time_bar.cpp)
add_library(voxplore::widgets ALIAS voxplore_widgets)
set_target_properties(voxplore_widgets PROPERTIES AUTOMOC ON)
target_include_directories(voxplore_widgets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(voxplore_widgets PUBLIC voxplore::renderer Qt6::Widgets Qt6::Concurrent PRIVATE voxplore::warnings)
