#include "common/volume/dicom_file.h"

#include <fmt/format.h>
#include <gdcmBitmap.h>
#include <gdcmDataSet.h>
#include <gdcmExplicitDataElement.h>
#include <gdcmImplicitDataElement.h>
#include <gdcmReader.h>
#include <gdcmSequenceOfItems.h>
#include <gdcmTrace.h>
#include <gdcmTransferSyntax.h>

#include <algorithm>
#include <charconv>
#include <cstring>
#include <filesystem>

#include "common/volume/volume_checks.h"

namespace vrc {

namespace {

// GDCM prints its warnings on stderr; vrc says what went wrong itself.
const bool kQuiet = [] {
  gdcm::Trace::DebugOff();
  gdcm::Trace::WarningOff();
  gdcm::Trace::ErrorOff();
  return true;
}();

const gdcm::Tag kPixelData(0x7fe0, 0x0010);

// Values as vrc needs them: text trimmed and parsed here, binary numbers in
// host order (GDCM swaps a big-endian data set's as it reads them).
class Fields {
 public:
  explicit Fields(const gdcm::DataSet& ds) : ds_(ds) {}

  // A text value (CS, UI, DS, IS, LO ...), without its padding; empty if absent.
  std::string text(std::uint16_t group, std::uint16_t element) const {
    const gdcm::ByteValue* bv = bytes(group, element);
    if (!bv || !bv->GetPointer()) return {};
    std::string s(bv->GetPointer(), bv->GetLength());
    const auto pad = [](char c) { return c == ' ' || c == '\0'; };
    while (!s.empty() && pad(s.back())) s.pop_back();
    std::size_t start = 0;
    while (start < s.size() && pad(s[start])) ++start;
    return s.substr(start);
  }
  // An unsigned short (US); `fallback` if absent or not two bytes.
  int us(std::uint16_t group, std::uint16_t element, int fallback) const {
    const gdcm::ByteValue* bv = bytes(group, element);
    if (!bv || !bv->GetPointer() || bv->GetLength() != 2) return fallback;
    std::uint16_t v;
    std::memcpy(&v, bv->GetPointer(), 2);
    return v;
  }
  // The numbers of a DS or IS value (backslash-separated); nullopt unless
  // there are exactly `count` of them, each a number.
  std::optional<std::vector<double>> numbers(std::uint16_t group, std::uint16_t element, std::size_t count) const {
    const std::string s = text(group, element);
    if (s.empty()) return std::nullopt;
    std::vector<double> out;
    std::size_t start = 0;
    while (start <= s.size()) {
      std::size_t end = s.find('\\', start);
      if (end == std::string::npos) end = s.size();
      std::string_view item(s.data() + start, end - start);
      while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
      while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
      if (!item.empty() && item.front() == '+') item.remove_prefix(1);
      double x = 0;
      const auto [ptr, ec] = std::from_chars(item.data(), item.data() + item.size(), x);
      if (item.empty() || ec != std::errc() || ptr != item.data() + item.size()) return std::nullopt;
      out.push_back(x);
      start = end + 1;
    }
    if (out.size() != count) return std::nullopt;
    return out;
  }
  std::optional<double> number(std::uint16_t group, std::uint16_t element) const {
    const auto v = numbers(group, element, 1);
    return v ? std::optional<double>((*v)[0]) : std::nullopt;
  }

 private:
  const gdcm::ByteValue* bytes(std::uint16_t group, std::uint16_t element) const {
    const gdcm::Tag tag(group, element);
    if (!ds_.FindDataElement(tag)) return nullptr;
    return ds_.GetDataElement(tag).GetByteValue();
  }
  const gdcm::DataSet& ds_;
};

std::string transfer_syntax_uid(const gdcm::File& f) {
  const Fields meta(f.GetHeader());
  return meta.text(0x0002, 0x0010);
}

// Keeps the low BitsStored bits of each value (the rest may hold overlays),
// sign-extended when the values are signed.
template <class U>
void keep_stored_bits(std::byte* data, std::size_t count, int bits_stored, bool sign) {
  constexpr int kBits = 8 * sizeof(U);
  if (bits_stored >= kBits) return;
  const U mask = static_cast<U>((U{1} << bits_stored) - 1);
  const U sign_bit = static_cast<U>(U{1} << (bits_stored - 1));
  for (std::size_t i = 0; i < count; ++i) {
    U v;
    std::memcpy(&v, data + i * sizeof(U), sizeof(U));
    v &= mask;
    if (sign && (v & sign_bit)) v |= static_cast<U>(~mask);
    std::memcpy(data + i * sizeof(U), &v, sizeof(U));
  }
}

}  // namespace

std::optional<DicomSlice> read_dicom_header(const std::string& file) {
  gdcm::Reader reader;
  reader.SetFileName(file.c_str());
  if (!reader.ReadUpToTag(kPixelData)) {
    // The meta group may have been read: a transfer syntax GDCM does not
    // know stops the parse of the rest, and is the better thing to say.
    const std::string ts = transfer_syntax_uid(reader.GetFile());
    if (!ts.empty() && gdcm::TransferSyntax::GetTSType(ts.c_str()) == gdcm::TransferSyntax::TS_END)
      fail(file, fmt::format("transfer syntax {} is not one vrc (GDCM) can read", quote(ts)));
    fail(file, "its DICOM header cannot be parsed (not DICOM, or damaged)");
  }
  const gdcm::File& f = reader.GetFile();
  const Fields d(f.GetDataSet());
  DicomSlice s;
  s.rows = d.us(0x0028, 0x0010, -1);
  if (s.rows < 0) return std::nullopt;  // no image
  s.file = file;
  s.series_uid = d.text(0x0020, 0x000e);
  s.modality = d.text(0x0008, 0x0060);
  s.description = d.text(0x0008, 0x103e);
  s.transfer_syntax = transfer_syntax_uid(f);
  s.columns = d.us(0x0028, 0x0011, 0);
  s.samples_per_pixel = d.us(0x0028, 0x0002, 1);
  s.photometric = d.text(0x0028, 0x0004);
  s.bits_allocated = d.us(0x0028, 0x0100, 0);
  s.bits_stored = d.us(0x0028, 0x0101, s.bits_allocated);
  s.high_bit = d.us(0x0028, 0x0102, s.bits_stored - 1);
  s.pixel_representation = d.us(0x0028, 0x0103, 0);
  if (const auto frames = d.number(0x0028, 0x0008)) s.frames = static_cast<int>(*frames);
  if (const auto p = d.numbers(0x0020, 0x0032, 3)) s.position = glm::dvec3((*p)[0], (*p)[1], (*p)[2]);
  if (const auto o = d.numbers(0x0020, 0x0037, 6)) {
    s.orientation.emplace();
    std::copy(o->begin(), o->end(), s.orientation->begin());
  }
  if (const auto p = d.numbers(0x0028, 0x0030, 2)) s.pixel_spacing = glm::dvec2((*p)[0], (*p)[1]);
  s.slice_gap = d.number(0x0018, 0x0088);
  if (!s.slice_gap) s.slice_gap = d.number(0x0018, 0x0050);
  s.slope = d.number(0x0028, 0x1053).value_or(1.0);
  s.intercept = d.number(0x0028, 0x1052).value_or(0.0);
  return s;
}

std::vector<std::byte> read_dicom_pixels(const DicomSlice& s) {
  gdcm::Reader reader;
  reader.SetFileName(s.file.c_str());
  if (!reader.Read()) fail(s.file, "cannot be read as DICOM (truncated or damaged?)");
  const gdcm::File& f = reader.GetFile();
  const gdcm::DataSet& ds = f.GetDataSet();
  if (!ds.FindDataElement(kPixelData) || ds.GetDataElement(kPixelData).IsEmpty())
    fail(s.file, "has no pixel data (7FE0,0010)");
  const gdcm::DataElement& pixels = ds.GetDataElement(kPixelData);
  const gdcm::TransferSyntax ts = f.GetHeader().GetDataSetTransferSyntax();
  if (ts == gdcm::TransferSyntax::TS_END)
    fail(s.file, fmt::format("transfer syntax {} is not one vrc can decode", quote(s.transfer_syntax)));
  // GDCM reads a file cut short without failing (it warns, and pads): the
  // elements it holds must fit the file. A deflated data set is smaller.
  if (ts != gdcm::TransferSyntax::DeflatedExplicitVRLittleEndian) {
    const std::uint64_t need =
        f.GetHeader().GetFullLength() + (ts.IsExplicit() ? std::uint64_t{ds.GetLength<gdcm::ExplicitDataElement>()}
                                                         : std::uint64_t{ds.GetLength<gdcm::ImplicitDataElement>()});
    std::error_code ec;
    const std::uint64_t size = std::filesystem::file_size(s.file, ec);
    if (!ec && size < need)
      fail(s.file, fmt::format("is cut short: its elements need {} bytes, the file has {}", need, size));
  }
  const std::size_t bytes = static_cast<std::size_t>(s.rows) * static_cast<std::size_t>(s.columns) *
                            static_cast<std::size_t>(s.bits_allocated / 8);
  if (!ts.IsEncapsulated()) {
    const gdcm::ByteValue* bv = pixels.GetByteValue();
    if (!bv || bv->GetLength() < bytes)
      fail(s.file, fmt::format("has {} bytes of pixel data, {} x {} pixels of {} bits need {}",
                               bv ? static_cast<std::uint32_t>(bv->GetLength()) : 0u, s.columns, s.rows,
                               s.bits_allocated, bytes));
  }
  gdcm::Bitmap image;
  image.SetNumberOfDimensions(2);
  image.SetDimension(0, static_cast<unsigned>(s.columns));
  image.SetDimension(1, static_cast<unsigned>(s.rows));
  image.SetPixelFormat(
      gdcm::PixelFormat(1, static_cast<unsigned short>(s.bits_allocated), static_cast<unsigned short>(s.bits_stored),
                        static_cast<unsigned short>(s.high_bit), static_cast<unsigned short>(s.pixel_representation)));
  image.SetPhotometricInterpretation(gdcm::PhotometricInterpretation::GetPIType(s.photometric.c_str()));
  image.SetTransferSyntax(ts);
  image.SetDataElement(pixels);
  if (image.GetBufferLength() != bytes)
    fail(s.file, fmt::format("GDCM sizes its pixels at {} bytes, not {}",
                             static_cast<std::size_t>(image.GetBufferLength()), bytes));
  std::vector<std::byte> out(bytes);
  if (!image.GetBuffer(reinterpret_cast<char*>(out.data())))
    fail(s.file, fmt::format("its pixel data cannot be decoded (transfer syntax {}, {})", s.transfer_syntax,
                             gdcm::TransferSyntax::GetTSString(ts)));
  const std::size_t count = bytes / static_cast<std::size_t>(s.bits_allocated / 8);
  const bool sign = s.pixel_representation == 1;
  switch (s.bits_allocated) {
    case 8:
      keep_stored_bits<std::uint8_t>(out.data(), count, s.bits_stored, sign);
      break;
    case 16:
      keep_stored_bits<std::uint16_t>(out.data(), count, s.bits_stored, sign);
      break;
    default:
      keep_stored_bits<std::uint32_t>(out.data(), count, s.bits_stored, sign);
      break;
  }
  return out;
}

std::vector<std::string> dicomdir_images(const std::string& dicomdir) {
  gdcm::Reader reader;
  reader.SetFileName(dicomdir.c_str());
  if (!reader.Read()) fail(dicomdir, "cannot be read as a DICOMDIR");
  const gdcm::File& f = reader.GetFile();
  const gdcm::DataSet& ds = f.GetDataSet();
  const gdcm::Tag records(0x0004, 0x1220);
  if (!ds.FindDataElement(records)) fail(dicomdir, "is neither a DICOM image nor a DICOMDIR");
  const gdcm::SmartPointer<gdcm::SequenceOfItems> items = ds.GetDataElement(records).GetValueAsSQ();
  if (!items) fail(dicomdir, "its DirectoryRecordSequence (0004,1220) cannot be read");
  std::vector<std::string> out;
  for (gdcm::SequenceOfItems::SizeType i = 1; i <= items->GetNumberOfItems(); ++i) {
    const Fields record(items->GetItem(i).GetNestedDataSet());
    if (record.text(0x0004, 0x1430) != "IMAGE") continue;
    std::string id = record.text(0x0004, 0x1500);
    if (id.empty()) fail(dicomdir, fmt::format("image record {} has no ReferencedFileID (0004,1500)", i));
    std::replace(id.begin(), id.end(), '\\', '/');
    out.push_back(std::move(id));
  }
  return out;
}

}  // namespace vrc
