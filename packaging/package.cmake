# Installation layout and the Debian package (CPack DEB): `cmake --build --preset release &&
# cpack --config build/release/CPackConfig.cmake -G DEB` writes voxplore_<version>_amd64.deb.
include(GNUInstallDirs)
install(FILES ${PROJECT_SOURCE_DIR}/resources/voxplore.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
install(FILES ${PROJECT_SOURCE_DIR}/resources/voxplore.svg
        DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)
install(FILES ${PROJECT_SOURCE_DIR}/resources/voxplore-mime.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/mime/packages
        RENAME voxplore.xml)
install(FILES ${PROJECT_SOURCE_DIR}/resources/io.github.voxplore.Voxplore.metainfo.xml
        DESTINATION ${CMAKE_INSTALL_DATADIR}/metainfo)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME voxplore)
set(CPACK_PACKAGE_VENDOR "Voxplore")
set(CPACK_PACKAGE_CONTACT "Voxplore developers <voxplore@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "https://github.com/voxplore/voxplore")
# The shared libraries the binary links (Qt6, OpenImageIO, HDF5, NetCDF, TBB, Highway, zlib) become
# Depends through dpkg-shlibdeps; the Qt platform plugin is named because it is loaded at run time.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "qt6-qpa-plugins")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "Explore scientific volume data on the CPU.\n Voxplore renders CT, MRI, simulation and microscopy volumes with a SIMD\n packet ray caster over an implicit min-max BVH, progressively, with a\n histogram transfer-function editor, lighting, sessions and screenshots.")
include(CPack)
