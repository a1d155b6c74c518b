<?xml version="1.0" encoding="UTF-8"?>
<mime-info xmlns="http://www.freedesktop.org/standards/shared-mime-info">
  <mime-type type="application/x-voxplore-session">
    <comment>Voxplore session</comment>
    <sub-class-of type="application/json"/>
    <glob pattern="*.voxplore"/>
    <icon name="voxplore"/>
  </mime-type>
</mime-info>
