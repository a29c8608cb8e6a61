// The skill store: versioned little-endian blob with CRC-32.
#include <CppUTest/TestHarness.h>

#include <cstring>
#include <vector>

#include "coop/adapt/skill_store.hpp"
#include "coop/dmp/cartesian_dmp.hpp"
#include "test_helpers.hpp"

using namespace coop;

namespace {
Skill random_skill(std::uint64_t seed) {
  test::Rng rng(seed);
  Skill s;
  for (CartesianDmp* d : {&s.absolute, &s.relative}) {
    CHECK(ok(make_dmp(DmpGains{}, 4.5, *d)));
    d->w_p = DmpShapeWeights::Random();
    d->w_o = DmpShapeWeights::Random();
    d->v = DmpSpeedWeights::Random() * 0.3;
    d->p0 = rng.vec3(-1, 1);
    d->g_p = rng.vec3(-1, 1);
    d->q0 = rng.quat();
    d->g_o = rng.quat();
  }
  s.position_covariance.weights = CovarianceWeights::Random();
  s.orientation_covariance.weights = CovarianceWeights::Random();
  s.repetitions = 7;
  return s;
}
bool same(const Skill& a, const Skill& b) {
  std::uint8_t ba[config::kSkillBlobCapacity], bb[config::kSkillBlobCapacity];
  std::size_t na = 0, nb = 0;
  CHECK(ok(save_skill(a, ba, sizeof ba, na)));
  CHECK(ok(save_skill(b, bb, sizeof bb, nb)));
  return na == nb && std::memcmp(ba, bb, na) == 0;
}
}  // namespace

TEST_GROUP(SkillStore){};

TEST(SkillStore, RoundTripIsBitExact) {
  const Skill s = random_skill(1);
  std::vector<std::uint8_t> blob(config::kSkillBlobCapacity);
  std::size_t n = 0;
  CHECK(ok(save_skill(s, blob.data(), blob.size(), n)));
  CHECK_EQUAL(skill_blob_size(), n);
  Skill back = random_skill(2);
  CHECK(ok(load_skill(blob.data(), n, back)));
  CHECK(same(s, back));
  CHECK(back.absolute.w_p == s.absolute.w_p);  // exact doubles
  CHECK(back.relative.g_o.coeffs() == s.relative.g_o.coeffs());
  CHECK(back.position_covariance.weights == s.position_covariance.weights);
  CHECK_EQUAL(7u, back.repetitions);
  // little-endian header
  CHECK_EQUAL('C', blob[0]);
  CHECK_EQUAL(kSkillBlobVersion, blob[4] | (blob[5] << 8));
}

TEST(SkillStore, EverySingleByteCorruptionIsRejectedAndTheSkillKept) {
  const Skill s = random_skill(3);
  std::vector<std::uint8_t> blob(config::kSkillBlobCapacity);
  std::size_t n = 0;
  CHECK(ok(save_skill(s, blob.data(), blob.size(), n)));
  const Skill current = random_skill(4);
  Skill target = current;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint8_t flip : {std::uint8_t(0x01), std::uint8_t(0x80), std::uint8_t(0xFF)}) {
      blob[i] ^= flip;
      const Status st = load_skill(blob.data(), n, target);
      CHECK(!ok(st));
      blob[i] ^= flip;
    }
  }
  CHECK(same(current, target));
  CHECK(ok(load_skill(blob.data(), n, target)));  // intact blob still loads
}

TEST(SkillStore, SpecificErrors) {
  const Skill s = random_skill(5);
  std::vector<std::uint8_t> blob(config::kSkillBlobCapacity);
  std::size_t n = 0;
  CHECK(ok(save_skill(s, blob.data(), blob.size(), n)));
  Skill t = s;
  CHECK(load_skill(blob.data(), n - 1, t) == Status::kBadSize);
  CHECK(load_skill(blob.data(), 10, t) == Status::kBadSize);
  std::vector<std::uint8_t> b2 = blob;
  b2[0] = 'X';
  CHECK(load_skill(b2.data(), n, t) == Status::kBadMagic);
  b2 = blob;
  b2[4] = 2;
  CHECK(load_skill(b2.data(), n, t) == Status::kBadVersion);
  b2 = blob;
  b2[100] ^= 0x10;
  CHECK(load_skill(b2.data(), n, t) == Status::kBadCrc);
  std::size_t w = 0;
  CHECK(save_skill(s, blob.data(), 100, w) == Status::kCapacityExceeded);
  Skill bad = s;
  bad.absolute.w_p(0, 0) = NAN;
  CHECK(save_skill(bad, blob.data(), blob.size(), w) == Status::kNonFinite);
}
