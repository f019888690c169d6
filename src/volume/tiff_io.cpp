// TIFF stacks through libtiff. Spacing follows ImageJ's convention, which Fiji, tifffile and
// most CT tools read: XResolution and YResolution are pixels a unit, the ImageDescription holds
// "unit=mm" and "spacing=<z pitch>". Anthesis adds "origin=x,y,z" to the same description (other
// readers ignore keys they do not know); TIFF has no place for a direction.
#include <tiffio.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <sstream>

#include "core/error.h"
#include "volume/io_detail.h"

namespace anthesis::volume::detail {
namespace {

struct TiffCloser {
  void operator()(TIFF* t) const { TIFFClose(t); }
};
using TiffPtr = std::unique_ptr<TIFF, TiffCloser>;

// libtiff reports through global handlers; the message of the last error is kept here and put
// into the exception, and warnings (unknown tags in a scanner's files) are dropped.
thread_local std::string last_tiff_error;
void on_error(const char* module, const char* fmt, va_list ap) {
  char buf[512];
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  last_tiff_error = std::string(module ? module : "") + (module ? ": " : "") + buf;
}
void on_warning(const char*, const char*, va_list) {}

TiffPtr open(const std::string& path, const char* mode) {
  TIFFSetErrorHandler(on_error);
  TIFFSetWarningHandler(on_warning);
  last_tiff_error.clear();
  TIFF* t = TIFFOpen(path.c_str(), mode);
  if (!t) {
    if (mode[0] == 'r' && !std::filesystem::exists(path)) throw IoError(path + ": no such file");
    if (mode[0] == 'r') throw FormatError(path + ": not a TIFF file (" + last_tiff_error + ")");
    throw IoError(path + ": cannot write (" + last_tiff_error + ")");
  }
  return TiffPtr(t);
}

// The ImageJ description's keys Anthesis reads: unit, spacing, origin.
struct Description {
  double unit_mm = 0;   // mm a unit; 0 when the unit is not given
  double z_spacing = 0;
  bool has_origin = false;
  Vec3 origin = Vec3::Zero();
};

double unit_to_mm(const std::string& u) {
  if (u == "mm") return 1.0;
  if (u == "micron" || u == "um" || u == "\\u00B5m" || u == "\xC2\xB5m") return 1e-3;
  if (u == "cm") return 10.0;
  if (u == "m") return 1000.0;
  if (u == "nm") return 1e-6;
  if (u == "inch") return 25.4;
  return 0;
}

Description parse_description(TIFF* t) {
  Description d;
  char* text = nullptr;
  if (!TIFFGetField(t, TIFFTAG_IMAGEDESCRIPTION, &text) || !text) return d;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string key = line.substr(0, eq), value = line.substr(eq + 1);
    try {
      if (key == "unit") d.unit_mm = unit_to_mm(value);
      if (key == "spacing") d.z_spacing = std::stod(value);
      if (key == "origin") {
        std::istringstream o(value);
        char comma = 0;
        o >> d.origin[0] >> comma >> d.origin[1] >> comma >> d.origin[2];
        d.has_origin = !o.fail() && d.origin.allFinite();
      }
    } catch (const std::exception&) {
      // A malformed value of a key someone else wrote is ignored, as ImageJ does.
    }
  }
  return d;
}

struct PageFormat {
  uint32_t width = 0, height = 0;
  uint16_t bits = 8, format = SAMPLEFORMAT_UINT, samples = 1;
  bool operator==(const PageFormat& o) const {
    return width == o.width && height == o.height && bits == o.bits && format == o.format && samples == o.samples;
  }
};

PageFormat page_format(TIFF* t, const std::string& path) {
  PageFormat p;
  TIFFGetField(t, TIFFTAG_IMAGEWIDTH, &p.width);
  TIFFGetField(t, TIFFTAG_IMAGELENGTH, &p.height);
  TIFFGetFieldDefaulted(t, TIFFTAG_BITSPERSAMPLE, &p.bits);
  TIFFGetFieldDefaulted(t, TIFFTAG_SAMPLEFORMAT, &p.format);
  TIFFGetFieldDefaulted(t, TIFFTAG_SAMPLESPERPIXEL, &p.samples);
  if (p.samples != 1) {
    throw FormatError(path + ": " + std::to_string(p.samples) + " samples a pixel; Anthesis reads grey TIFF stacks only");
  }
  const bool ok = (p.format == SAMPLEFORMAT_UINT && (p.bits == 8 || p.bits == 16 || p.bits == 32)) ||
                  (p.format == SAMPLEFORMAT_INT && (p.bits == 8 || p.bits == 16 || p.bits == 32)) ||
                  (p.format == SAMPLEFORMAT_IEEEFP && (p.bits == 32 || p.bits == 64));
  if (!ok) throw FormatError(path + ": " + std::to_string(p.bits) + "-bit samples of format " + std::to_string(p.format) + " are not supported");
  if (p.width == 0 || p.height == 0) throw FormatError(path + ": an empty page");
  return p;
}

std::string type_name(const PageFormat& p) {
  const std::string base = p.format == SAMPLEFORMAT_IEEEFP ? "float" : p.format == SAMPLEFORMAT_INT ? "int" : "uint";
  return p.format == SAMPLEFORMAT_IEEEFP ? (p.bits == 32 ? "float" : "double") : base + std::to_string(p.bits);
}

VoxelType target_type(const PageFormat& p) {
  if (p.format == SAMPLEFORMAT_UINT && p.bits == 8) return VoxelType::u8;
  if (p.format == SAMPLEFORMAT_UINT && p.bits == 16) return VoxelType::u16;
  return VoxelType::f32;
}

// One page's pixels, decoded from strips or tiles, as bytes in the file's sample type.
std::vector<uint8_t> read_page_bytes(TIFF* t, const PageFormat& p, const std::string& path) {
  const size_t bytes_per = p.bits / 8;
  std::vector<uint8_t> out(static_cast<size_t>(p.width) * p.height * bytes_per);
  if (TIFFIsTiled(t)) {
    uint32_t tw = 0, th = 0;
    TIFFGetField(t, TIFFTAG_TILEWIDTH, &tw);
    TIFFGetField(t, TIFFTAG_TILELENGTH, &th);
    std::vector<uint8_t> tile(static_cast<size_t>(TIFFTileSize(t)));
    for (uint32_t y = 0; y < p.height; y += th) {
      for (uint32_t x = 0; x < p.width; x += tw) {
        if (TIFFReadTile(t, tile.data(), x, y, 0, 0) < 0) throw FormatError(path + ": a broken tile (" + last_tiff_error + ")");
        for (uint32_t r = 0; r < th && y + r < p.height; ++r) {
          const uint32_t n = std::min(tw, p.width - x);
          std::memcpy(&out[((static_cast<size_t>(y) + r) * p.width + x) * bytes_per], &tile[static_cast<size_t>(r) * tw * bytes_per],
                      n * bytes_per);
        }
      }
    }
  } else {
    const tstrip_t strips = TIFFNumberOfStrips(t);
    size_t offset = 0;
    for (tstrip_t s = 0; s < strips; ++s) {
      const tmsize_t n = TIFFReadEncodedStrip(t, s, out.data() + offset, static_cast<tmsize_t>(out.size() - offset));
      if (n < 0) throw FormatError(path + ": a broken strip (" + last_tiff_error + ")");
      offset += static_cast<size_t>(n);
    }
    if (offset < out.size()) throw FormatError(path + ": a page ends early (" + std::to_string(offset) + " of " + std::to_string(out.size()) + " bytes)");
  }
  return out;
}

template <typename T>
void store_page(Volume<T>& v, int64_t k, const std::vector<uint8_t>& bytes, const PageFormat& p) {
  const size_t n = static_cast<size_t>(p.width) * p.height;
  T* dst = &v.data[static_cast<size_t>(k) * n];
  auto load = [&](auto tag) {
    using S = decltype(tag);
    const S* src = reinterpret_cast<const S*>(bytes.data());
    for (size_t q = 0; q < n; ++q) dst[q] = static_cast<T>(src[q]);
  };
  if (p.format == SAMPLEFORMAT_IEEEFP) {
    p.bits == 32 ? load(float{}) : load(double{});
  } else if (p.format == SAMPLEFORMAT_INT) {
    p.bits == 8 ? load(int8_t{}) : p.bits == 16 ? load(int16_t{}) : load(int32_t{});
  } else {
    p.bits == 8 ? load(uint8_t{}) : p.bits == 16 ? load(uint16_t{}) : load(uint32_t{});
  }
}

// Reads every full-resolution page of every file into one volume, k in file then page order.
AnyVolume read_pages(const std::vector<std::string>& paths, VolumeFileInfo& info, bool single_file) {
  // First pass: count pages and check they agree.
  PageFormat first;
  Description desc;
  float xres = 0, yres = 0;
  uint16_t res_unit = RESUNIT_NONE;
  int64_t pages = 0;
  for (size_t f = 0; f < paths.size(); ++f) {
    TiffPtr t = open(paths[f], "r");
    do {
      uint32_t subfile = 0;
      TIFFGetFieldDefaulted(t.get(), TIFFTAG_SUBFILETYPE, &subfile);
      if (subfile & FILETYPE_REDUCEDIMAGE) continue;  // thumbnails
      const PageFormat p = page_format(t.get(), paths[f]);
      if (pages == 0) {
        first = p;
        desc = parse_description(t.get());
        TIFFGetField(t.get(), TIFFTAG_XRESOLUTION, &xres);
        TIFFGetField(t.get(), TIFFTAG_YRESOLUTION, &yres);
        TIFFGetFieldDefaulted(t.get(), TIFFTAG_RESOLUTIONUNIT, &res_unit);
      } else if (!(p == first)) {
        throw FormatError(paths[f] + ": page " + std::to_string(pages) + " is " + std::to_string(p.width) + " x " +
                          std::to_string(p.height) + " " + type_name(p) + ", the first " + std::to_string(first.width) +
                          " x " + std::to_string(first.height) + " " + type_name(first));
      }
      ++pages;
    } while (TIFFReadDirectory(t.get()));
  }
  if (pages == 0) throw FormatError(paths.front() + ": no full-resolution page");

  Grid g;
  g.dims = {first.width, first.height, pages};
  // Spacing: ImageJ's unit when given, else the TIFF resolution unit (inch or cm); a file that
  // says nothing has 1 mm voxels.
  double unit = desc.unit_mm;
  if (unit == 0) unit = res_unit == RESUNIT_INCH ? 25.4 : res_unit == RESUNIT_CENTIMETER ? 10.0 : 1.0;
  if (xres > 0 && std::isfinite(xres)) g.spacing[0] = unit / xres;
  if (yres > 0 && std::isfinite(yres)) g.spacing[1] = unit / yres;
  if (desc.z_spacing > 0 && std::isfinite(desc.z_spacing)) g.spacing[2] = desc.z_spacing * unit;
  if (desc.has_origin) g.origin = desc.origin;
  try {
    g.check(paths.front());
  } catch (const InputError& e) {
    if (g.dims[0] > 0 && g.dims[1] > 0 && g.dims[2] > 0 && std::string(e.what()).find("2^31") != std::string::npos) throw;
    throw FormatError(e.what());
  }
  info.stored_type = type_name(first);
  info.files = static_cast<int64_t>(paths.size());
  info.format = single_file ? VolumeFormat::tiff : VolumeFormat::tiff_slices;

  AnyVolume out;
  switch (target_type(first)) {
    case VoxelType::u8: out = Volume<uint8_t>(g); break;
    case VoxelType::u16: out = Volume<uint16_t>(g); break;
    case VoxelType::f32: out = Volume<float>(g); break;
  }
  int64_t k = 0;
  for (const std::string& path : paths) {
    TiffPtr t = open(path, "r");
    do {
      uint32_t subfile = 0;
      TIFFGetFieldDefaulted(t.get(), TIFFTAG_SUBFILETYPE, &subfile);
      if (subfile & FILETYPE_REDUCEDIMAGE) continue;
      const auto bytes = read_page_bytes(t.get(), first, path);
      std::visit([&](auto& vol) { store_page(vol, k, bytes, first); }, out);
      ++k;
    } while (TIFFReadDirectory(t.get()));
  }
  return out;
}

std::string description_of(const Grid& g, int64_t images) {
  std::ostringstream d;
  d.precision(17);
  d << "ImageJ=1.11a\nimages=" << images << "\nslices=" << images << "\nunit=mm\nspacing=" << g.spacing[2]
    << "\nloop=false\norigin=" << g.origin[0] << "," << g.origin[1] << "," << g.origin[2] << "\n";
  return d.str();
}

template <typename T>
void write_page(TIFF* t, const Volume<T>& v, int64_t k, const std::string& description, bool compress, int64_t page,
                int64_t pages, const std::string& path) {
  const auto w = static_cast<uint32_t>(v.grid.dims[0]), h = static_cast<uint32_t>(v.grid.dims[1]);
  TIFFSetField(t, TIFFTAG_IMAGEWIDTH, w);
  TIFFSetField(t, TIFFTAG_IMAGELENGTH, h);
  TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, static_cast<uint16_t>(sizeof(T) * 8));
  TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, uint16_t{1});
  TIFFSetField(t, TIFFTAG_SAMPLEFORMAT, static_cast<uint16_t>(std::is_floating_point_v<T> ? SAMPLEFORMAT_IEEEFP : SAMPLEFORMAT_UINT));
  TIFFSetField(t, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
  TIFFSetField(t, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
  TIFFSetField(t, TIFFTAG_COMPRESSION, compress ? COMPRESSION_ADOBE_DEFLATE : COMPRESSION_NONE);
  if (compress) TIFFSetField(t, TIFFTAG_PREDICTOR, std::is_floating_point_v<T> ? PREDICTOR_FLOATINGPOINT : PREDICTOR_HORIZONTAL);
  TIFFSetField(t, TIFFTAG_XRESOLUTION, static_cast<float>(1.0 / v.grid.spacing[0]));
  TIFFSetField(t, TIFFTAG_YRESOLUTION, static_cast<float>(1.0 / v.grid.spacing[1]));
  TIFFSetField(t, TIFFTAG_RESOLUTIONUNIT, uint16_t{RESUNIT_NONE});
  TIFFSetField(t, TIFFTAG_ROWSPERSTRIP, static_cast<uint32_t>(std::max<size_t>(1, size_t{65536} / (size_t{w} * sizeof(T)))));
  if (pages > 1) {
    TIFFSetField(t, TIFFTAG_SUBFILETYPE, uint32_t{FILETYPE_PAGE});
    TIFFSetField(t, TIFFTAG_PAGENUMBER, static_cast<uint16_t>(page), static_cast<uint16_t>(std::min<int64_t>(pages, 65535)));
  }
  if (page == 0) TIFFSetField(t, TIFFTAG_IMAGEDESCRIPTION, description.c_str());
  std::vector<T> row(w);
  for (uint32_t y = 0; y < h; ++y) {
    std::memcpy(row.data(), &v.data[static_cast<size_t>(v.index(0, y, k))], w * sizeof(T));
    if (TIFFWriteScanline(t, row.data(), y, 0) < 0) throw IoError(path + ": " + last_tiff_error);
  }
  if (!TIFFWriteDirectory(t)) throw IoError(path + ": " + last_tiff_error);
}

// XResolution is a float in TIFF: a spacing survives to about 1e-7 relative, which is why the
// round trip of a TIFF keeps spacing within that, not exactly.
void check_tiff_grid(const Grid& g) {
  if (!g.direction.isIdentity(1e-9)) {
    throw InputError("TIFF cannot hold a volume's direction; write NRRD, NIfTI or MetaImage for a rotated volume");
  }
}

}  // namespace

AnyVolume read_tiff(const std::string& path, VolumeFileInfo& info) { return read_pages({path}, info, true); }

AnyVolume read_tiff_slices(const std::vector<std::string>& paths, VolumeFileInfo& info) {
  return read_pages(paths, info, false);
}

void write_tiff(const AnyVolume& v, const std::string& path, bool compress) {
  const Grid& g = grid_of(v);
  check_tiff_grid(g);
  // BigTIFF ("w8") once the classic format's 4 GiB offsets would overflow.
  const double bytes = static_cast<double>(g.voxel_count()) * (type_of(v) == VoxelType::u8 ? 1 : type_of(v) == VoxelType::u16 ? 2 : 4);
  TiffPtr t = open(path, bytes > 3.5e9 ? "w8" : "w");
  const std::string desc = description_of(g, g.dims[2]);
  std::visit(
      [&](const auto& vol) {
        for (int64_t k = 0; k < g.dims[2]; ++k) write_page(t.get(), vol, k, desc, compress, k, g.dims[2], path);
      },
      v);
}

void write_tiff_slices(const AnyVolume& v, const std::string& folder, bool compress) {
  const Grid& g = grid_of(v);
  check_tiff_grid(g);
  std::visit(
      [&](const auto& vol) {
        for (int64_t k = 0; k < g.dims[2]; ++k) {
          char name[32];
          std::snprintf(name, sizeof name, "slice_%04lld.tif", static_cast<long long>(k));
          const std::string path = (std::filesystem::path(folder) / name).string();
          TiffPtr t = open(path, "w");
          // Each slice says where it sits, so one slice read alone knows its position.
          Grid slice = g;
          slice.origin = g.point_of(Vec3(0, 0, static_cast<double>(k)));
          write_page(t.get(), vol, k, description_of(slice, 1), compress, 0, 1, path);
        }
      },
      v);
}

}  // namespace anthesis::volume::detail
