// A learned skill in a file (coop/hal/posix/skill_file.hpp): saved atomically, loaded through the store's checks.
#include <CppUTest/TestHarness.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <unistd.h>

#include "coop/dmp/cartesian_dmp.hpp"
#include "coop/hal/posix/skill_file.hpp"
#include "temp_dir.hpp"
#include "test_helpers.hpp"

using namespace coop;
using coop::hal::posix::load_skill_file;
using coop::hal::posix::save_skill_file;
using coop::hal::posix::SkillFileOutcome;

namespace {

using coop::test::TempDir;

std::unique_ptr<Skill> a_skill(std::uint64_t seed, std::uint32_t repetitions) {
  test::Rng rng(seed);
  auto s = std::make_unique<Skill>();
  for (CartesianDmp* d : {&s->absolute, &s->relative}) {
    CHECK(ok(make_dmp(DmpGains{}, 4.5, *d)));
    d->w_p = DmpShapeWeights::Random();
    d->v = DmpSpeedWeights::Random() * 0.3;
    d->p0 = rng.vec3(-1, 1);
    d->g_p = rng.vec3(-1, 1);
    d->q0 = rng.quat();
    d->g_o = rng.quat();
  }
  s->position_covariance.weights = CovarianceWeights::Random();
  s->repetitions = repetitions;
  return s;
}


/// Flip one byte of a file in place.
void corrupt(const std::string& path, long offset) {
  std::FILE* f = std::fopen(path.c_str(), "r+b");
  CHECK(f != nullptr);
  CHECK(std::fseek(f, offset, SEEK_SET) == 0);
  const int c = std::fgetc(f);
  CHECK(std::fseek(f, offset, SEEK_SET) == 0);
  std::fputc(c ^ 0x5a, f);
  std::fclose(f);
}

}  // namespace

TEST_GROUP(SkillFile){};

TEST(SkillFile, SavedThenLoadedIsTheSameSkill) {
  TempDir d("coop-skill-file");
  const std::string f = d.path + "/skill.coop";
  const auto saved = a_skill(3, 8);
  CHECK(save_skill_file(f.c_str(), *saved).ok());
  auto loaded = a_skill(4, 1);
  CHECK(load_skill_file(f.c_str(), *loaded).ok());
  CHECK_EQUAL(8u, loaded->repetitions);
  CHECK(loaded->absolute.w_p == saved->absolute.w_p);
  CHECK(loaded->absolute.g_p == saved->absolute.g_p);
  CHECK(loaded->position_covariance.weights == saved->position_covariance.weights);
}

TEST(SkillFile, ACorruptOrMissingFileIsRefusedAndTheSkillIsUnchanged) {
  TempDir d("coop-skill-file");
  const std::string f = d.path + "/skill.coop";
  CHECK(save_skill_file(f.c_str(), *a_skill(5, 2)).ok());
  corrupt(f, 100);
  auto target = a_skill(6, 9);
  const auto before = std::make_unique<Skill>(*target);
  const SkillFileOutcome bad = load_skill_file(f.c_str(), *target);
  CHECK(bad.file.ok());
  CHECK(bad.skill == Status::kBadCrc);
  CHECK_FALSE(bad.ok());
  CHECK_EQUAL(9u, target->repetitions);
  CHECK(target->absolute.w_p == before->absolute.w_p);
  corrupt(f, 0);  // the magic
  CHECK(load_skill_file(f.c_str(), *target).skill == Status::kBadMagic);
  const SkillFileOutcome missing = load_skill_file((d.path + "/none").c_str(), *target);
  CHECK_EQUAL(ENOENT, missing.file.error);
  CHECK_EQUAL(9u, target->repetitions);
  // truncated: the store's size check
  CHECK(::truncate(f.c_str(), 50) == 0);
  CHECK(load_skill_file(f.c_str(), *target).skill != Status::kOk);
  CHECK_EQUAL(9u, target->repetitions);
}

TEST(SkillFile, ASkillTheStoreRefusesIsNeverWrittenAndThePreviousFileStays) {
  TempDir d("coop-skill-file");
  const std::string f = d.path + "/skill.coop";
  CHECK(save_skill_file(f.c_str(), *a_skill(7, 3)).ok());
  auto bad = a_skill(8, 4);
  bad->absolute.g_p.x() = NAN;
  const SkillFileOutcome o = save_skill_file(f.c_str(), *bad);
  CHECK(o.skill == Status::kNonFinite);
  CHECK(o.file.ok());  // nothing was attempted
  auto back = a_skill(9, 0);
  CHECK(load_skill_file(f.c_str(), *back).ok());
  CHECK_EQUAL(3u, back->repetitions);
}
