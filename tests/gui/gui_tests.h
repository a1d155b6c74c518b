// The test classes of gui_tests, one per file.
#pragma once

#include <QObject>
#include <functional>
#include <memory>
#include <vector>

namespace voxplore::test {

std::unique_ptr<QObject> makeWidgetTests();
std::unique_ptr<QObject> makeWindowTests();
std::unique_ptr<QObject> makeInteractionTests();
std::unique_ptr<QObject> makeLayoutTests();
std::unique_ptr<QObject> makeFileTests();
std::unique_ptr<QObject> makeCutTests();
std::unique_ptr<QObject> makeViewTests();
std::unique_ptr<QObject> makeSliceTests();
std::unique_ptr<QObject> makeCropHandleTests();
std::unique_ptr<QObject> makeSliceDisplayTests();
std::unique_ptr<QObject> makeMeasureTests();
std::unique_ptr<QObject> makeOpaqueSliceTests();
std::unique_ptr<QObject> makeTimeTests();

/// Every class, in the order they run.
inline std::vector<std::function<std::unique_ptr<QObject>()>> guiTestClasses() {
  return {makeWidgetTests,     makeWindowTests,       makeInteractionTests, makeLayoutTests,
          makeFileTests,       makeCutTests,          makeViewTests,        makeSliceTests,
          makeCropHandleTests, makeSliceDisplayTests, makeMeasureTests,     makeOpaqueSliceTests,
          makeTimeTests};
}

}  // namespace voxplore::test
