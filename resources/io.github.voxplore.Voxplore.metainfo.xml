<?xml version="1.0" encoding="UTF-8"?>
<component type="desktop-application">
  <id>io.github.voxplore.Voxplore</id>
  <metadata_license>CC0-1.0</metadata_license>
  <name>Voxplore</name>
  <summary>Explore scientific volume data on the CPU</summary>
  <description>
    <p>
      Voxplore renders CT and MRI scans, simulation output and microscopy stacks at full
      resolution on an ordinary workstation or laptop, without a GPU: a SIMD packet ray caster
      over an implicit min-max BVH delivers the image progressively while you shape the transfer
      function over the volume's histogram, light it and turn it around.
    </p>
    <p>It opens NRRD, NIfTI, HDF5, TIFF stacks and raw files, saves sessions that reopen to the
      identical image, and exports screenshots up to 8192 x 8192 pixels as PNG, TIFF or EXR.</p>
  </description>
  <launchable type="desktop-id">voxplore.desktop</launchable>
  <provides>
    <binary>voxplore</binary>
    <mediatype>application/x-voxplore-session</mediatype>
  </provides>
  <categories>
    <category>Science</category>
    <category>Graphics</category>
  </categories>
  <content_rating type="oars-1.1"/>
  <releases>
    <release version="0.1.0" date="2026-12-14"/>
  </releases>
</component>
