#include "visnav/io/base64.hpp"

#include <gtest/gtest.h>

#include <random>

#include "visnav/core/error.hpp"

namespace visnav::io {
namespace {

TEST(Base64, Rfc4648TestVectors) {
  const std::pair<const char*, const char*> vectors[] = {{"", ""},
                                                         {"f", "Zg=="},
                                                         {"fo", "Zm8="},
                                                         {"foo", "Zm9v"},
                                                         {"foob", "Zm9vYg=="},
                                                         {"fooba", "Zm9vYmE="},
                                                         {"foobar", "Zm9vYmFy"}};
  for (const auto& [plain, encoded] : vectors) {
    EXPECT_EQ(base64_encode(plain), encoded) << plain;
    EXPECT_EQ(base64_decode(encoded), plain) << encoded;
  }
}

TEST(Base64, HighBytesUseTheWholeAlphabet) {
  EXPECT_EQ(base64_encode(std::string("\xff\xff\xff", 3)), "////");
  EXPECT_EQ(base64_encode(std::string("\xfb\xef\xbe", 3)), "++++");
  EXPECT_EQ(base64_encode(std::string("\0\0\0", 3)), "AAAA");
}

TEST(Base64, RandomBinaryRoundTrips) {
  std::mt19937 rng(42);
  for (std::size_t n = 0; n < 300; n += 7) {
    std::string bytes(n, '\0');
    for (auto& c : bytes) c = static_cast<char>(rng() & 0xff);
    const std::string enc = base64_encode(bytes);
    EXPECT_EQ(enc.size(), (n + 2) / 3 * 4);
    EXPECT_EQ(base64_decode(enc), bytes);
  }
}

TEST(Base64, InvalidInputIsAnError) {
  EXPECT_THROW(base64_decode("Zm9v!"), visnav::Error);
  EXPECT_THROW(base64_decode("Zm9"), visnav::Error);
  EXPECT_THROW(base64_decode("Zg==Zg=="), visnav::Error);
  EXPECT_EQ(base64_decode("Zm9v\nYmFy"), "foobar");
}

}  // namespace
}  // namespace visnav::io
