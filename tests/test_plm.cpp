// The TI phase light modulator's packing (cgh/slm_profile.h PlmLayout, the "plm" packing of
// cgh/slm_encoding.h): the profile's table, the electrode map on hand-worked cells, every
// slot's round trip, the quantisation to the nearest state phase against TI's rule written out
// here, and the GPU encoder against the CPU reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <iostream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "holocast/cgh/slm_encoding.h"
#include "holocast/cgh/slm_profile.h"
#include "holocast/gpu/slm_encode_pass.h"
#include "holocast/cgh/error.h"
#include "tests/vulkan_support.h"

namespace holocast {
namespace {

using Complex = std::complex<float>;
using cgh::Packing;
using cgh::PackingKind;
using cgh::PlmLayout;
using cgh::SlmEncoding;

constexpr double kTwoPi = 2.0 * std::numbers::pi;

Packing p67() { return cgh::loadSlmProfile("ti-dlp6750-plm").packing; }

// A small layout of another shape: one row of three cells, the data flipped vertically.
Packing rowOfThree() {
  Packing p(PackingKind::Plm, 1);
  p.plm.displacementRatios = {0.0, 0.3, 0.55, 0.7, 0.8, 0.9, 0.95, 1.0};
  p.plm.memoryLut = {5, 0, 7, 1, 6, 2, 4, 3};
  p.plm.rows = 1;
  p.plm.cols = 3;
  p.plm.electrodeBit = {2, 0, 1};
  p.plm.flipRows = true;
  return p;
}

// Bitplane p of an R, G, B frame pixel (planes G0..7, R0..7, B0..7).
int plane(const std::vector<uint8_t>& frame, size_t pixel, int p) {
  const int channel = p < 8 ? 1 : p < 16 ? 0 : 2;
  return (frame[3 * pixel + size_t(channel)] >> (p & 7)) & 1;
}

std::vector<Complex> randomField(int width, int height, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal;
  std::vector<Complex> field(size_t(width) * size_t(height));
  for (Complex& c : field) c = {normal(rng), normal(rng)};
  return field;
}

TEST(PlmLayout, TheProfileCarriesTisTableForThe067InchPlm) {
  const cgh::SlmProfile profile = cgh::loadSlmProfile("ti-dlp6750-plm");
  const PlmLayout& plm = profile.packing.plm;
  EXPECT_EQ(profile.width, 1358);
  EXPECT_EQ(profile.height, 800);
  EXPECT_DOUBLE_EQ(profile.pitchMetres, 10.8e-6);
  EXPECT_EQ(plm.states(), 16);
  EXPECT_EQ(plm.rows, 2);
  EXPECT_EQ(plm.cols, 2);
  EXPECT_EQ(plm.electrodeBit, (std::vector<uint8_t>{1, 3, 0, 2}));  // [[1, 3], [0, 2]]
  EXPECT_FALSE(plm.flipRows);
  EXPECT_TRUE(plm.flipCols);
  EXPECT_EQ(plm.memoryLut,
            (std::vector<uint8_t>{3, 2, 1, 7, 0, 6, 5, 4, 11, 10, 9, 8, 15, 14, 13, 12}));
  // TI's convention: the largest displacement is 15/16 of 2π.
  const std::vector<double> phases = plm.statePhases();
  EXPECT_DOUBLE_EQ(phases.front(), 0.0);
  EXPECT_DOUBLE_EQ(phases.back(), kTwoPi * 15.0 / 16.0);
  EXPECT_NEAR(phases[8], 0.3274 * kTwoPi * 15.0 / 16.0, 1e-12);
  EXPECT_EQ(profile.packing.slots(), 24);
  EXPECT_EQ(profile.packing.patternBits(), 1);
}

TEST(PlmPacking, TwoPixelsCellByCellAsWorkedByHand) {
  // States 0 and 8: memory values 3 (bits 0, 1) and 11 (bits 0, 1, 3). Cells [[1, 3], [0, 2]]:
  //   pixel 0: top (bit 1, bit 3) = 1 0, bottom (bit 0, bit 2) = 1 0
  //   pixel 1: top = 1 1, bottom = 1 0
  // unflipped rows: 1 0 1 1 / 1 0 1 0; the horizontal data flip reverses each row.
  const Packing packing = p67();
  const std::vector<uint16_t> states = {0, 8};
  std::vector<uint8_t> frame(4 * 2 * 3, 0);
  cgh::packLevels(packing, states, 2, 0, frame);
  const int expected[2][4] = {{1, 1, 0, 1}, {0, 1, 0, 1}};
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x) {
      SCOPED_TRACE("cell (" + std::to_string(x) + ", " + std::to_string(y) + ")");
      const size_t pixel = size_t(y) * 4 + size_t(x);
      EXPECT_EQ(plane(frame, pixel, 0), expected[y][x]);
      EXPECT_EQ(frame[3 * pixel + 1], expected[y][x]);  // slot 0 is G bit 0 and nothing else
      EXPECT_EQ(frame[3 * pixel], 0);
      EXPECT_EQ(frame[3 * pixel + 2], 0);
    }
  // Slot 9 is R bit 1, here with the states swapped: unflipped rows 1 1 1 0 / 1 0 1 0, flipped
  // 0 1 1 1 / 0 1 0 1. Slot 0 (G bit 0) stays.
  cgh::packLevels(packing, std::vector<uint16_t>{8, 0}, 2, 9, frame);
  const int swapped[2][4] = {{0, 1, 1, 1}, {0, 1, 0, 1}};
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x) {
      const size_t pixel = size_t(y) * 4 + size_t(x);
      EXPECT_EQ(frame[3 * pixel], swapped[y][x] << 1);
      EXPECT_EQ(frame[3 * pixel + 1], expected[y][x]);
    }
  EXPECT_EQ(cgh::unpackLevels(packing, frame, 0, 2, 1), states);
  EXPECT_EQ(cgh::unpackLevels(packing, frame, 9, 2, 1), (std::vector<uint16_t>{8, 0}));
}

TEST(PlmPacking, EverySlotRoundTripsAndLeavesTheOthers) {
  for (const Packing& packing : {p67(), rowOfThree()}) {
    SCOPED_TRACE(std::to_string(packing.plm.rows) + "x" + std::to_string(packing.plm.cols));
    const int w = 13, h = 7;
    const size_t frameBytes = size_t(w * packing.cellsX()) * size_t(h * packing.cellsY()) * 3;
    std::vector<uint8_t> frame(frameBytes, 0);
    std::mt19937 rng(11);
    std::uniform_int_distribution<int> state(0, packing.plm.states() - 1);
    std::vector<std::vector<uint16_t>> slots(24);
    for (int s = 0; s < 24; ++s) {
      for (int k = 0; k < w * h; ++k) slots[size_t(s)].push_back(uint16_t(state(rng)));
      cgh::packLevels(packing, slots[size_t(s)], w, s, frame);
    }
    for (int s = 0; s < 24; ++s)
      EXPECT_EQ(cgh::unpackLevels(packing, frame, s, w, h), slots[size_t(s)]) << "slot " << s;
    // A row width that does not divide the levels, or a state beyond the LUT, is refused.
    EXPECT_THROW(cgh::packLevels(packing, slots[0], w + 1, 0, frame), Error);
    std::vector<uint16_t> beyond = slots[0];
    beyond[5] = uint16_t(packing.plm.states());
    EXPECT_THROW(cgh::packLevels(packing, beyond, w, 0, frame), Error);
  }
  // The plm packing refuses the calls that do not say the frame's size.
  std::vector<uint8_t> frame(4 * 3, 0);
  EXPECT_THROW(cgh::packLevels(p67(), std::vector<uint16_t>{0}, 0, frame), Error);
  EXPECT_THROW(cgh::unpackLevels(p67(), frame, 0, size_t(1)), Error);
}

TEST(PlmQuantisation, EachPhaseTakesTheNearestStateAsTisRuleDoes) {
  // TI's ti_plm quantize, written out: the state phases, the midpoints between neighbours and 2π
  // as bucket edges, the state = number of edges at or below the phase, modulo N.
  const cgh::SlmProfile profile = cgh::loadSlmProfile("ti-dlp6750-plm");
  const std::vector<double> phases = profile.packing.plm.statePhases();
  std::vector<double> edges;
  for (size_t k = 0; k < phases.size(); ++k)
    edges.push_back(0.5 * (phases[k] + (k + 1 < phases.size() ? phases[k + 1] : kTwoPi)));
  const int n = int(phases.size());
  auto tiState = [&](double phi) {
    return int(std::upper_bound(edges.begin(), edges.end(), phi) - edges.begin()) % n;
  };

  SlmEncoding e = cgh::encodingForProfile(profile, 633e-9);
  e.width = 200;
  e.height = 100;
  e.validate();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uniform(0.0, kTwoPi);
  std::vector<Complex> field(size_t(e.width) * size_t(e.height));
  std::vector<double> phi(field.size());
  for (size_t k = 0; k < field.size(); ++k) {
    phi[k] = uniform(rng);
    field[k] = Complex(float(std::cos(phi[k])), float(std::sin(phi[k])));
    phi[k] = std::arg(std::complex<double>(field[k]));  // the phase the float sample has
    if (phi[k] < 0) phi[k] += kTwoPi;
  }
  // The state centres themselves, exactly.
  for (int s = 0; s < n; ++s) {
    field[size_t(s)] = Complex(float(std::cos(phases[size_t(s)])), float(std::sin(phases[size_t(s)])));
    phi[size_t(s)] = std::arg(std::complex<double>(field[size_t(s)]));
    if (phi[size_t(s)] < 0) phi[size_t(s)] += kTwoPi;
  }
  const std::vector<uint16_t> got = cgh::encodeLevels(e, field);
  for (int s = 0; s < n; ++s) EXPECT_EQ(got[size_t(s)], s) << "state centre " << s;
  // The 65536-entry LUT resolves a phase to 2π/65536: only phases within half an entry of an
  // edge may land on the neighbouring state.
  size_t differ = 0;
  for (size_t k = 0; k < field.size(); ++k) {
    const int expected = tiState(phi[k]);
    if (got[k] == expected) continue;
    ++differ;
    double nearest = kTwoPi;
    for (double edge : edges) nearest = std::min(nearest, std::abs(phi[k] - edge));
    EXPECT_LE(nearest, kTwoPi / 65536 * 0.5 + 1e-12) << "phase " << phi[k];
    const int d = std::abs(int(got[k]) - expected);
    EXPECT_EQ(std::min(d, n - d), 1) << "phase " << phi[k];
  }
  std::cout << "[ measured ] PLM quantisation: " << differ << " of " << field.size()
            << " phases off TI's rule (each within 2pi/131072 of a bucket edge)\n";
  EXPECT_LE(double(differ), 1e-3 * double(field.size()));
}

TEST(PlmGpu, TheEncoderAgreesWithTheCpuReferenceInEverySlot) {
  auto ctx = test::makeValidatedContext();
  const cgh::SlmProfile profile = cgh::loadSlmProfile("ti-dlp6750-plm");
  struct Case {
    Packing packing;
    int w, h;
    bool stateLut;  // the profile's state LUT, or the uniform rule over the states
  };
  const Case cases[] = {{p67(), 37, 23, true}, {rowOfThree(), 7, 5, false}, {p67(), 16, 9, false}};
  size_t total = 0, differing = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(std::to_string(c.w) + "x" + std::to_string(c.h));
    SlmEncoding e;
    if (c.stateLut) e = cgh::encodingForProfile(profile, 633e-9);
    e.width = c.w;
    e.height = c.h;
    e.pitchMetres = 10.8e-6;
    e.wavelengthMetres = 633e-9;
    e.packing = c.packing;
    e.phaseLevels = c.packing.plm.states();
    e.blaze = {0.11, -0.04};
    e.validate();
    gpu::SlmEncoder encoder(*ctx, e);
    std::vector<uint8_t> cpu(e.frameBytes(), 0), frame;
    for (int slot : {0, 1, 13, 23}) {
      const std::vector<Complex> field = randomField(c.w, c.h, 40 + uint32_t(slot));
      cgh::packLevels(e.packing, cgh::encodeLevels(e, field), e.width, slot, cpu);
      frame = encoder.encode(field, slot);
      ASSERT_EQ(frame.size(), e.frameBytes());
      for (int s : {0, 1, 13, 23}) {
        if (s > slot) break;
        const std::vector<uint16_t> g = cgh::unpackLevels(e.packing, frame, s, c.w, c.h);
        const std::vector<uint16_t> r = cgh::unpackLevels(e.packing, cpu, s, c.w, c.h);
        for (size_t k = 0; k < g.size(); ++k) {
          ++total;
          if (g[k] == r[k]) continue;
          ++differing;
          const int d = std::abs(int(g[k]) - int(r[k]));
          EXPECT_EQ(std::min(d, e.packing.plm.states() - d), 1);
        }
      }
    }
    // Cells outside any slot written stay 0 (only bitplanes 0, 1, 13, 23 were touched).
    for (size_t p = 0; p < frame.size() / 3; ++p)
      for (int q = 0; q < 24; ++q)
        if (q != 0 && q != 1 && q != 13 && q != 23) {
          ASSERT_EQ(plane(frame, p, q), 0);
        }
  }
  std::cout << "[ measured ] PLM GPU vs CPU: " << differing << " of " << total
            << " states differ\n";
  EXPECT_LE(double(differing), 1e-4 * double(total));
  EXPECT_NO_VALIDATION(*ctx);
}

TEST(PlmOptics, ABlazeThroughThePlmStatesDiffractsIntoThePredictedOrder) {
  // A blaze of 1/8 cycle per pixel on a flat field, quantised to the PLM's 16 uneven states:
  // the reflected row exp(i·phase(state)) must put its light into DFT bin N/8 (the +1 order, as
  // the grating equation puts it), with an efficiency no lower than the quantisation allows:
  // every phase is within half the widest gap g between neighbouring states (circularly), so
  // |mean exp(i·error)| >= cos(g/2) and the +1 order keeps at least cos²(g/2) of the light.
  const cgh::SlmProfile profile = cgh::loadSlmProfile("ti-dlp6750-plm");
  SlmEncoding e = cgh::encodingForProfile(profile, 633e-9);
  const int n = 64;
  e.width = n;
  e.height = 1;
  e.blaze = {1.0 / 8.0, 0};
  e.validate();
  const std::vector<uint16_t> states =
      cgh::encodeLevels(e, std::vector<Complex>(size_t(n), Complex(1, 0)));
  const std::vector<double> phases = profile.packing.plm.statePhases();
  double widest = kTwoPi - phases.back() + phases.front();
  for (size_t k = 1; k < phases.size(); ++k) widest = std::max(widest, phases[k] - phases[k - 1]);
  std::vector<double> power(size_t(n), 0.0);
  double total = 0;
  for (int k = 0; k < n; ++k) {
    std::complex<double> sum = 0;
    for (int x = 0; x < n; ++x)
      sum += std::polar(1.0, phases[states[size_t(x)]] - kTwoPi * double(k) * double(x) / n);
    power[size_t(k)] = std::norm(sum);
    total += power[size_t(k)];
  }
  const size_t peak = size_t(std::max_element(power.begin(), power.end()) - power.begin());
  const double efficiency = power[size_t(n / 8)] / total;
  const double bound = std::pow(std::cos(widest / 2), 2);
  std::cout << "[ measured ] PLM blaze 1/8 c/px: +1 order efficiency " << efficiency
            << " (widest state gap " << widest << " rad: at least " << bound << ")\n";
  EXPECT_EQ(peak, size_t(n / 8));
  EXPECT_GE(efficiency, bound);
}

TEST(PlmPlanes, AllSlotsPutsTheHologramInEveryBitplaneOnCpuAndGpu) {
  // cgh::kAllSlots (the stream's default, --planes repeat): every slot holds the hologram.
  auto ctx = test::makeValidatedContext();
  const int w = 19, h = 11;
  for (const std::string name : {"plm", "bitplane:4", "bitplane:1", "bitplane:5"}) {
    SCOPED_TRACE(name);
    SlmEncoding e;
    e.width = w;
    e.height = h;
    e.pitchMetres = 10.8e-6;
    e.wavelengthMetres = 633e-9;
    e.packing = name == "plm" ? p67() : cgh::parsePacking(name, "--packing");
    e.phaseLevels = e.packing.capacity();
    e.validate();
    const std::vector<Complex> field = randomField(w, h, 9);
    const std::vector<uint16_t> levels = cgh::encodeLevels(e, field);
    std::vector<uint8_t> cpu(e.frameBytes(), 0);
    cgh::packLevels(e.packing, levels, w, cgh::kAllSlots, cpu);
    for (int s = 0; s < e.packing.slots(); ++s)
      EXPECT_EQ(cgh::unpackLevels(e.packing, cpu, s, w, h), levels) << "slot " << s;
    gpu::SlmEncoder encoder(*ctx, e);
    encoder.encode(randomField(w, h, 10), 0);  // an older hologram in slot 0, overwritten below
    EXPECT_EQ(encoder.encode(field, cgh::kAllSlots), cpu);
  }
  EXPECT_NO_VALIDATION(*ctx);
}

TEST(PlmProfile, APlmPackingNeedsItsLayoutAndRefusesABadOne) {
  SlmEncoding e;
  e.width = 8;
  e.height = 4;
  e.pitchMetres = 10.8e-6;
  e.wavelengthMetres = 633e-9;
  e.packing = cgh::parsePacking("plm", "--packing");
  e.phaseLevels = 16;
  try {
    e.validate();
    ADD_FAILURE() << "validate() accepted plm without a layout";
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::Usage);
    EXPECT_NE(std::string(error.what()).find("ti-dlp6750-plm"), std::string::npos) << error.what();
  }
  const std::string base = R"({"name": "plm", "vendor": "v", "model": "m", "resolution": [8, 4],
    "pitch_m": 1e-5, "bit_depth": 2, "phase_levels": 4, "packing": "plm", "refresh_hz": 1440,
    "wavelength_range_m": [5e-7, 6e-7], "fill_factor": null, "phase_stroke_rad": 4.7,
    "phase_stroke_wavelength_m": 5.32e-7, "display": null,
    "usb": {"vendor_id": "0x0451", "product_id": "0xC900"}, "source": "test",
    "plm": {"displacement_ratios": [0, 0.2, 0.6, 1], "memory_lut": [1, 3, 0, 2],
            "electrode_layout": [[0], [1]], "data_flip": [true, false]}})";
  const cgh::SlmProfile ok = cgh::parseSlmProfile(base, "plm.json");
  EXPECT_EQ(ok.packing.plm.rows, 2);
  EXPECT_EQ(ok.packing.plm.cols, 1);
  EXPECT_TRUE(ok.packing.plm.flipRows);
  struct Bad {
    std::string from, to, expected;
  };
  const Bad bad[] = {
      {"[0, 0.2, 0.6, 1]", "[0, 0.6, 0.2, 1]", "strictly increase"},
      {"[0, 0.2, 0.6, 1]", "[0.1, 0.2, 0.6, 1]", "start at 0 and end at 1"},
      {"[1, 3, 0, 2]", "[1, 3, 3, 2]", "names the value 3 twice"},
      {"[1, 3, 0, 2]", "[1, 3, 0, 4]", "memory_lut[3]"},
      {"[1, 3, 0, 2]", "[1, 3, 0]", "one value per displacement ratio"},
      {"[[0], [1]]", "[[0], [0]]", "names bit 0 twice"},
      {"[[0], [1]]", "[[0, 1], [2]]", "same length"},
      {"[true, false]", "[1, 0]", "true or false"},
      {"\"phase_levels\": 4", "\"phase_levels\": 3", "must be the 4 states"},
      {"\"data_flip\"", "\"flip\"", "\"plm.flip\" is not a profile key"},
  };
  for (const Bad& b : bad) {
    SCOPED_TRACE(b.expected);
    std::string text = base;
    const size_t at = text.find(b.from);
    ASSERT_NE(at, std::string::npos);
    text.replace(at, b.from.size(), b.to);
    try {
      cgh::parseSlmProfile(text, "plm.json");
      ADD_FAILURE() << "accepted";
    } catch (const Error& error) {
      EXPECT_EQ(error.kind(), ErrorKind::Input);
      EXPECT_NE(std::string(error.what()).find(b.expected), std::string::npos) << error.what();
    }
  }
  // Eight cells take memory values up to 255, more than a 32-bit mask of the values seen holds:
  // 8 and 40 are two values (found by tests/fuzz: the mask shifted by 40).
  std::string eight = base;
  eight.replace(eight.find("[[0], [1]]"), 10, "[[0, 1, 2, 3], [4, 5, 6, 7]]");
  eight.replace(eight.find("[1, 3, 0, 2]"), 12, "[0, 8, 40, 255]");
  EXPECT_EQ(cgh::parseSlmProfile(eight, "plm.json").packing.plm.memoryLut,
            (std::vector<uint8_t>{0, 8, 40, 255}));
  // A "plm" object on another packing, and packing plm without one.
  std::string other = base;
  other.replace(other.find("\"packing\": \"plm\""), 16, "\"packing\": \"gray8\"");
  EXPECT_THROW(cgh::parseSlmProfile(other, "plm.json"), Error);
  std::string none = base.substr(0, base.find(",\n    \"plm\"")) + "}";
  EXPECT_THROW(cgh::parseSlmProfile(none, "plm.json"), Error);
}

}  // namespace
}  // namespace holocast