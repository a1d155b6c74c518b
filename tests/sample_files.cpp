#include "sample_files.h"

#include <OpenImageIO/imageio.h>
#include <hdf5.h>
#include <zlib.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <mutex>
#include <stdexcept>

#include "io/hdf5_reader.h"
#include "io/metaimage_writer.h"
#include "io/netcdf_writer.h"
#include "io/nifti_writer.h"
#include "vtk_writer.h"

namespace voxplore::test {
namespace {

std::string fileBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string ramp(std::size_t n, int bytesPerVoxel) {
  std::string s(n * static_cast<std::size_t>(bytesPerVoxel), '\0');
  for (std::size_t i = 0; i < s.size(); ++i) s[i] = static_cast<char>((i * 37) & 0xff);
  return s;
}

SampleFile nrrd(const std::string& name, const std::string& fields, const std::string& payload) {
  SampleFile f;
  f.name = name;
  f.bytes = "NRRD0004\n";
  std::size_t at = f.bytes.size();
  f.fields.push_back(0);
  for (std::size_t i = 0; i < fields.size(); ++i)
    if (i == 0 || fields[i - 1] == '\n') f.fields.push_back(at + i);
  f.bytes += fields;
  f.bytes += "\n";
  f.headerBytes = f.bytes.size();
  f.bytes += payload;
  return f;
}

SampleFile metaImage(const std::string& name, const std::string& fields,
                     const std::string& payload) {
  SampleFile f;
  f.name = name;
  for (std::size_t i = 0; i < fields.size(); ++i)
    if (i == 0 || fields[i - 1] == '\n') f.fields.push_back(i);
  f.bytes = fields;
  f.headerBytes = f.bytes.size();
  f.bytes += payload;
  return f;
}

SampleFile nifti(const std::string& name, const NiftiHeader& h, const std::string& payload,
                 bool gz) {
  SampleFile f;
  f.name = name;
  std::string bytes = niftiHeaderBytes(h);
  bytes.resize(static_cast<std::size_t>(h.voxOffset), '\0');
  bytes += payload;
  f.bytes = gz ? gzipBytes(bytes) : bytes;
  if (!gz) {
    f.fields = {0,  40,  42,  44,  46,  70,  72,  76,  80,  84,
                88, 108, 112, 116, 252, 254, 280, 296, 312, 344};
    f.headerBytes = static_cast<std::size_t>(h.voxOffset);
  }
  return f;
}

void check(long long status, const char* what) {
  if (status < 0) throw std::runtime_error(std::string("sample HDF5 call failed: ") + what);
}

SampleFile hdf5(const std::filesystem::path& scratch, const std::string& name, bool chunked) {
  const std::string path = (scratch / name).string();
  {
    std::lock_guard<std::mutex> lock(hdf5Mutex());
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    check(file, "H5Fcreate");
    const hsize_t shape[3] = {3, 4, 5};  // z, y, x
    const hid_t space = H5Screate_simple(3, shape, nullptr);
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    if (chunked) {
      const hsize_t chunk[3] = {1, 4, 5};
      check(H5Pset_chunk(dcpl, 3, chunk), "H5Pset_chunk");
      check(H5Pset_shuffle(dcpl), "H5Pset_shuffle");
      check(H5Pset_deflate(dcpl, 6), "H5Pset_deflate");
    }
    const hid_t type = chunked ? H5T_STD_U16LE : H5T_STD_U8LE;
    const hid_t group = H5Gcreate2(file, "/exported", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const hid_t ds = H5Dcreate2(group, "data", type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    check(ds, "H5Dcreate2");
    const std::string values = ramp(60, chunked ? 2 : 1);
    check(H5Dwrite(ds, chunked ? H5T_NATIVE_UINT16 : H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL,
                   H5P_DEFAULT, values.data()),
          "H5Dwrite");
    const hsize_t three = 3;
    const hid_t aspace = H5Screate_simple(1, &three, nullptr);
    const hid_t attr =
        H5Acreate2(ds, "element_size_um", H5T_IEEE_F64LE, aspace, H5P_DEFAULT, H5P_DEFAULT);
    const double spacing[3] = {2.0, 0.5, 0.5};
    check(H5Awrite(attr, H5T_NATIVE_DOUBLE, spacing), "H5Awrite");
    H5Aclose(attr);
    H5Sclose(aspace);
    H5Dclose(ds);
    H5Gclose(group);
    H5Pclose(dcpl);
    H5Sclose(space);
    H5Fclose(file);
  }
  SampleFile f;
  f.name = name;
  f.bytes = fileBytes(path);
  for (std::size_t i = 0; i < 2048 && i < f.bytes.size(); i += 8) f.fields.push_back(i);
  return f;
}

SampleFile tiff(const std::filesystem::path& scratch, const std::string& name, OIIO::TypeDesc type,
                const char* compression, const std::string& description = "") {
  const std::string path = (scratch / name).string();
  const int w = 5, h = 4, d = 3;
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw std::runtime_error("sample TIFF: " + OIIO::geterror());
  OIIO::ImageSpec spec(w, h, 1, type);
  spec.attribute("compression", compression);
  const std::string pixels = ramp(static_cast<std::size_t>(w * h), static_cast<int>(type.size()));
  for (int z = 0; z < d; ++z) {
    if (z == 0 && !description.empty()) spec.attribute("ImageDescription", description);
    if (z == 1) spec.erase_attribute("ImageDescription");
    const auto mode = z == 0 ? OIIO::ImageOutput::Create : OIIO::ImageOutput::AppendSubimage;
    if (!out->open(path, spec, mode) || !out->write_image(type, pixels.data()))
      throw std::runtime_error("sample TIFF: " + out->geterror());
  }
  out->close();
  SampleFile f;
  f.name = name;
  f.bytes = fileBytes(path);
  for (std::size_t i = 0; i < f.bytes.size(); i += 2) f.fields.push_back(i);
  return f;
}

SampleFile vtkLegacy(const std::string& name, const VtkType& type, bool binary) {
  SampleFile f;
  f.name = name;
  f.bytes = vtkLegacyFile(VtkGrid{}, {vtkRamp("density", type, 60)}, binary);
  f.bytes.pop_back();  // no newline after the data: a file one byte short must be refused
  const std::size_t data = f.bytes.find("LOOKUP_TABLE default\n") + 21;
  for (std::size_t i = 0; i < data; ++i)
    if (i == 0 || f.bytes[i - 1] == '\n') f.fields.push_back(i);
  f.headerBytes = binary ? data : 0;  // ASCII: cutting a number short leaves a number
  return f;
}

SampleFile vti(const std::string& name, const VtkType& type, const VtiOptions& o) {
  SampleFile f;
  f.name = name;
  f.bytes = vtiFile(VtkGrid{}, {vtkRamp("density", type, 60)}, o);
  // Each element and attribute value; for appended data, points inside the data (a file cut
  // in its closing tags still holds the data, as VTK reads it).
  const std::size_t appended = f.bytes.find("   _");
  const std::size_t end = appended == std::string::npos ? f.bytes.size() : appended + 4;
  for (std::size_t i = 0; i < end; ++i)
    if (f.bytes[i] == '<' || (i > 0 && f.bytes[i - 1] == '=' && f.bytes[i] == '"'))
      f.fields.push_back(i);
  if (appended != std::string::npos) {
    const std::size_t last = f.bytes.find("\n  </AppendedData>");
    for (std::size_t k = 1; k < 8; ++k) f.fields.push_back(end + (last - end) * k / 8);
    f.fields.push_back(last - 1);
  }
  return f;
}

/// A NetCDF file written by libnetcdf: a (time,) z, y, x variable with coordinates, packing and a
/// fill value; its header's first 512 bytes are fields, every 4 (the classic header is 4-byte
/// words).
SampleFile netcdf(const std::filesystem::path& scratch, const std::string& name, int cmode,
                  bool series) {
  NcSpec spec;
  if (series) spec.dims.push_back({"time", 0});
  spec.dims.insert(spec.dims.end(), {{"z", 3}, {"y", 4}, {"x", 5}});
  spec.records = 2;
  NcVarSpec v;
  v.name = series ? "temp" : "density";
  v.type = series ? NC_SHORT : NC_FLOAT;
  v.dims = {"z", "y", "x"};
  if (series) v.dims.insert(v.dims.begin(), "time");
  v.values = ncRamp(3, 4, 5, series ? 2 : 1);
  v.values[1] = -1;
  v.attrs = {{"_FillValue", v.type, {-1}}};
  if (series) v.attrs.push_back({"scale_factor", NC_FLOAT, {0.5}});
  if (cmode & NC_NETCDF4) {
    v.deflate = true;
    v.chunks = series ? std::vector<std::size_t>{1, 1, 4, 5} : std::vector<std::size_t>{1, 4, 5};
  }
  spec.vars.push_back(v);
  NcVarSpec x;
  x.name = "x";
  x.type = NC_DOUBLE;
  x.dims = {"x"};
  x.values = {0, 0.5, 1, 1.5, 2};
  spec.vars.push_back(x);
  const std::string path = (scratch / name).string();
  writeNetcdf(path, spec, cmode);
  SampleFile f;
  f.name = name;
  f.bytes = fileBytes(path);
  for (std::size_t i = 0; i < 512 && i < f.bytes.size(); i += 4) f.fields.push_back(i);
  return f;
}

}  // namespace

std::string gzipBytes(const std::string& bytes) {
  z_stream z{};
  if (deflateInit2(&z, 9, Z_DEFLATED, 15 + 16, 9, Z_DEFAULT_STRATEGY) != Z_OK)
    throw std::runtime_error("deflateInit2 failed");
  std::string out(deflateBound(&z, bytes.size()) + 64, '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  z.avail_in = static_cast<uInt>(bytes.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int rc = deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  if (rc != Z_STREAM_END) throw std::runtime_error("deflate failed");
  return out;
}

std::vector<SampleFile> sampleFiles(const std::filesystem::path& scratch) {
  std::vector<SampleFile> s;
  s.push_back(nrrd("u8.nrrd",
                   "type: uint8\ndimension: 3\nsizes: 5 4 3\nencoding: raw\nspacings: 1 1 2\n",
                   ramp(60, 1)));
  s.push_back(
      nrrd("u16gz.nrrd",
           "type: unsigned short\ndimension: 3\nsizes: 5 4 3\nendian: big\nencoding: gzip\n"
           "space: left-posterior-superior\nspace directions: (0.5,0,0) (0,-0.5,0) (0,0,2)\n"
           "space origin: (10,20,30)\n",
           gzipBytes(ramp(60, 2))));
  s.push_back(
      nrrd("f32.nrrd",
           "type: float\ndimension: 3\nsizes: 5 4 3\nendian: little\nencoding: raw\nbyte skip: 0\n",
           std::string(240, '\0')));
  NiftiHeader h;
  h.dim[1] = 5;
  h.dim[2] = 4;
  h.dim[3] = 3;
  h.datatype = 4;  // int16
  h.bitpix = 16;
  h.pixdim[1] = 0.9f;
  h.pixdim[3] = 1.5f;
  h.sformCode = 1;
  h.srow[0][3] = -10;
  s.push_back(nifti("i16.nii", h, ramp(60, 2), false));
  h.datatype = 2;
  h.bitpix = 8;
  h.sclSlope = 2;
  h.sclInter = 1;
  s.push_back(nifti("u8.nii.gz", h, ramp(60, 1), true));
  s.push_back(hdf5(scratch, "contiguous.h5", false));
  s.push_back(hdf5(scratch, "chunked.h5", true));
  s.push_back(tiff(scratch, "u8.tif", OIIO::TypeDesc::UINT8, "zip"));
  s.push_back(tiff(scratch, "u16.tif", OIIO::TypeDesc::UINT16, "none"));
  s.push_back(tiff(scratch, "ome.tif", OIIO::TypeDesc::UINT16, "zip",
                   "<?xml version=\"1.0\"?><OME><Image><Pixels DimensionOrder=\"XYCZT\" "
                   "SizeX=\"5\" SizeY=\"4\" SizeZ=\"3\" SizeC=\"1\" SizeT=\"1\" "
                   "PhysicalSizeX=\"0.5\" PhysicalSizeY=\"0.5\" PhysicalSizeZ=\"2\" "
                   "PhysicalSizeZUnit=\"\xc2\xb5m\"><Channel Name=\"DAPI\"/></Pixels></Image>"
                   "</OME>"));
  const auto& types = vtkTypes();
  s.push_back(vtkLegacy("u16.vtk", types[2], true));
  s.push_back(vtkLegacy("f32.vtk", types[8], false));
  VtiOptions o;
  o.zlib = true;
  o.uint64Header = true;
  o.blockSize = 32;
  s.push_back(vti("zlib.vti", types[3], o));
  o = VtiOptions();
  o.format = "binary";
  o.bigEndian = true;
  s.push_back(vti("b64.vti", types[3], o));
  o = VtiOptions();
  o.base64 = true;
  o.zlib = true;
  o.blockSize = 50;
  s.push_back(vti("appb64.vti", types[9], o));
  o = VtiOptions();
  o.format = "ascii";
  s.push_back(vti("ascii.vti", types[4], o));
  s.push_back(metaImage("u16be.mha",
                        "ObjectType = Image\nNDims = 3\nBinaryData = True\n"
                        "BinaryDataByteOrderMSB = True\nCompressedData = False\n"
                        "TransformMatrix = 1 0 0 0 1 0 0 0 1\nOffset = 10 20 30\n"
                        "ElementSpacing = 0.5 0.5 2\nDimSize = 5 4 3\nElementType = MET_USHORT\n"
                        "ElementDataFile = LOCAL\n",
                        ramp(60, 2)));
  const std::string zlib = zlibBytes(ramp(60, 1));
  s.push_back(metaImage("u8z.mha",
                        "ObjectType = Image\nNDims = 3\nBinaryData = True\nCompressedData = True\n"
                        "CompressedDataSize = " +
                            std::to_string(zlib.size()) +
                            "\nAnatomicalOrientation = RAI\nDimSize = 5 4 3\n"
                            "ElementType = MET_UCHAR\nElementDataFile = LOCAL\n",
                        zlib));
  s.push_back(metaImage("f64.mha",
                        "NDims = 3\nDimSize = 5 4 3\nElementSize = 1 1 3\n"
                        "ElementNumberOfChannels = 1\nElementType = MET_DOUBLE\n"
                        "ElementDataFile = LOCAL\n",
                        std::string(480, '\0')));
  SampleFile raw;
  raw.name = "i16.raw";
  raw.bytes = ramp(60, 2);
  raw.raw = "5x4x3:int16be:0.5,0.5,1";
  s.push_back(raw);
  s.push_back(netcdf(scratch, "classic.nc", 0, false));
  s.push_back(netcdf(scratch, "series64.nc", NC_64BIT_OFFSET, true));
  s.push_back(netcdf(scratch, "deflate4.nc", NC_NETCDF4, false));
  s.push_back(netcdf(scratch, "series4.nc", NC_NETCDF4, true));
  return s;
}

void writeChannelTiff(const std::string& path, int channels) {
  const int w = 5, h = 4, d = 3;
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw std::runtime_error("channel TIFF: " + OIIO::geterror());
  OIIO::ImageSpec spec(w, h, 1, OIIO::TypeDesc::UINT16);
  const std::string xml =
      "<?xml version=\"1.0\"?><OME><Image><Pixels DimensionOrder=\"XYCZT\" SizeX=\"5\" "
      "SizeY=\"4\" SizeZ=\"3\" SizeC=\"" +
      std::to_string(channels) + "\" SizeT=\"1\"></Pixels></Image></OME>";
  for (int z = 0; z < d; ++z)
    for (int c = 0; c < channels; ++c) {
      const bool first = z == 0 && c == 0;
      if (first) spec.attribute("ImageDescription", xml);
      if (!first) spec.erase_attribute("ImageDescription");
      std::vector<std::uint16_t> px;
      for (int i = 0; i < w * h; ++i) px.push_back(std::uint16_t(1000 * c + 100 * z + i));
      const auto mode = first ? OIIO::ImageOutput::Create : OIIO::ImageOutput::AppendSubimage;
      if (!out->open(path, spec, mode) || !out->write_image(OIIO::TypeDesc::UINT16, px.data()))
        throw std::runtime_error("channel TIFF: " + out->geterror());
    }
  out->close();
}

}  // namespace voxplore::test
