// BatchLoader: the batches depend only on (seed, cursor) — not on the worker count or on where a
// run was resumed — every example comes once per epoch, and augmentation is seeded.
#include "vla/train/batch_loader.h"

#include <gtest/gtest.h>

#include <set>

#include "vla/train/augment.h"

namespace vla::train {
namespace {

// Example i: a 6×6 image filled with i, instruction "i".
class CountingSource : public ExampleSource {
 public:
  explicit CountingSource(std::size_t n, std::string kind = "frames")
      : ExampleSource(std::move(kind), "memory"), n_(n) {}
  std::size_t size() const override { return n_; }
  Example get(std::size_t i) const override {
    Example e;
    Image img(6, 6, 3);
    for (auto& p : img.pixels) p = static_cast<std::uint8_t>(i * 10 % 256);
    img.at(0, 0, 0) = 0;
    img.at(5, 5, 2) = 255;
    e.observation.images["front"] = img;
    e.observation.instruction = std::to_string(i);
    return e;
  }
  std::vector<std::string> texts() const override { return {}; }

 private:
  std::size_t n_;
};

// CountingSource whose examples can be mirrored: mirror() marks the text.
class MirrorableSource : public CountingSource {
 public:
  using CountingSource::CountingSource;
  bool mirror(Example& e) const override {
    e.text = "mirrored";
    return true;
  }
};

std::vector<std::string> ids(const LoaderBatch& b) {
  std::vector<std::string> out;
  for (const auto& e : b.examples) out.push_back(e.observation.instruction);
  return out;
}

BatchLoader::Options options(int workers) {
  BatchLoader::Options o;
  o.batch_size = 4;
  o.workers = workers;
  o.queue_depth = 3;
  o.seed = 99;
  o.augment.shift_px = 1;
  o.augment.brightness = 0.2;
  return o;
}

TEST(BatchLoader, SameBatchesForAnyWorkerCountAndCursor) {
  BatchLoader::Sources sources = {std::make_shared<CountingSource>(10),
                                  std::make_shared<CountingSource>(7, "qa")};
  const std::vector<double> weights = {2.0, 1.0};
  BatchLoader one(sources, weights, options(1), 0);
  BatchLoader three(sources, weights, options(3), 0);
  std::vector<LoaderBatch> first;
  std::set<std::size_t> used_sources;
  for (int k = 0; k < 12; ++k) {
    LoaderBatch a = one.next();
    LoaderBatch b = three.next();
    EXPECT_EQ(a.index, k);
    EXPECT_EQ(a.source, b.source);
    EXPECT_EQ(ids(a), ids(b));
    for (std::size_t j = 0; j < a.examples.size(); ++j) {
      EXPECT_EQ(a.examples[j].observation.images.at("front"),
                b.examples[j].observation.images.at("front"));
    }
    used_sources.insert(a.source);
    first.push_back(std::move(a));
  }
  EXPECT_EQ(used_sources.size(), 2u);  // the mix draws from both
  BatchLoader resumed(sources, weights, options(2), 5);
  for (int k = 5; k < 12; ++k) {
    LoaderBatch r = resumed.next();
    EXPECT_EQ(r.index, k);
    EXPECT_EQ(ids(r), ids(first[k]));
  }
}

TEST(BatchLoader, EachExampleOncePerEpoch) {
  BatchLoader::Sources sources = {std::make_shared<CountingSource>(12)};
  BatchLoader loader(sources, {1.0}, options(2), 0);
  std::multiset<std::string> epoch;
  for (int k = 0; k < 3; ++k) {
    for (auto& id : ids(loader.next())) epoch.insert(id);
  }
  ASSERT_EQ(epoch.size(), 12u);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(epoch.count(std::to_string(i)), 1u) << i;
  // The next epoch is another order.
  std::vector<std::string> second;
  for (int k = 0; k < 3; ++k) {
    for (auto& id : ids(loader.next())) second.push_back(id);
  }
  std::vector<std::string> again;
  BatchLoader fresh(sources, {1.0}, options(1), 0);
  for (int k = 0; k < 3; ++k) {
    for (auto& id : ids(fresh.next())) again.push_back(id);
  }
  EXPECT_NE(second, again);
}

TEST(BatchLoader, WorkerErrorsSurfaceInNext) {
  class Failing : public CountingSource {
   public:
    Failing() : CountingSource(4) {}
    Example get(std::size_t) const override { throw std::runtime_error("broken png"); }
  };
  BatchLoader loader({std::make_shared<Failing>()}, {1.0}, options(1), 0);
  EXPECT_THROW(
      {
        try {
          loader.next();
        } catch (const std::runtime_error& e) {
          EXPECT_STREQ(e.what(), "broken png");
          throw;
        }
      },
      std::runtime_error);
}

TEST(BatchLoader, MirrorsOnlyExamplesWhoseSourceCanMirrorThem) {
  BatchLoader::Options o = options(1);
  o.augment = AugmentConfig{};
  o.augment.hflip = 1.0;
  for (bool mirrorable : {true, false}) {
    std::shared_ptr<ExampleSource> src;
    if (mirrorable) {
      src = std::make_shared<MirrorableSource>(5);
    } else {
      src = std::make_shared<CountingSource>(5);
    }
    BatchLoader loader({src}, {1.0}, o, 0);
    const LoaderBatch b = loader.next();
    for (const Example& e : b.examples) {
      const Image plain =
          src->get(std::stoul(e.observation.instruction)).observation.images.at("front");
      const Image& got = e.observation.images.at("front");
      if (mirrorable) {
        EXPECT_EQ(e.text, "mirrored");
        EXPECT_EQ(got, mirror_image(plain));
        EXPECT_NE(got, plain);  // the marked corners moved
      } else {
        EXPECT_EQ(e.text, "");
        EXPECT_EQ(got, plain);
      }
    }
  }
}

TEST(Augment, MirrorImageReversesEachRow) {
  Image img(3, 2, 3);
  for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = static_cast<std::uint8_t>(i);
  const Image m = mirror_image(img);
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 3; ++x) {
      for (int k = 0; k < 3; ++k) EXPECT_EQ(m.at(x, y, k), img.at(2 - x, y, k));
    }
  }
  EXPECT_EQ(mirror_image(m), img);
}

TEST(Augment, SeededAndSizePreserving) {
  Image img(8, 8, 3);
  for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = static_cast<std::uint8_t>(i);
  AugmentConfig c;
  c.shift_px = 2;
  c.brightness = 0.3;
  c.contrast = 0.3;
  c.saturation = 0.3;
  Rng a(5), b(5), other(6);
  const Image x = augment_image(img, c, a);
  EXPECT_EQ(x, augment_image(img, c, b));
  EXPECT_NE(x, augment_image(img, c, other));
  EXPECT_EQ(x.width, 8);
  EXPECT_EQ(x.height, 8);
  EXPECT_NE(x, img);
  Rng r(1);
  EXPECT_EQ(augment_image(img, AugmentConfig{}, r), img);  // nothing enabled: unchanged
}

}  // namespace
}  // namespace vla::train
