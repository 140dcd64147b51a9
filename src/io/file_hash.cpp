#include <navee/core/error.hpp>
#include <navee/core/progress.hpp>
#include <navee/io/file_hash.hpp>

#include <openssl/evp.h>

#include <cstdio>
#include <memory>
#include <vector>

namespace navee {

namespace {

// OpenSSL's EVP digest uses the CPU's SHA extensions where present (a 4 GiB model hashes in seconds).
class Sha256 {
 public:
  Sha256() : ctx_(EVP_MD_CTX_new(), &EVP_MD_CTX_free) {
    if (!ctx_ || EVP_DigestInit_ex(ctx_.get(), EVP_sha256(), nullptr) != 1) fail("sha256: OpenSSL digest init failed");
  }
  void update(const void* data, size_t n) {
    if (EVP_DigestUpdate(ctx_.get(), data, n) != 1) fail("sha256: OpenSSL digest update failed");
  }
  std::string hex() {
    unsigned char md[EVP_MAX_MD_SIZE];
    unsigned int len = 0;
    if (EVP_DigestFinal_ex(ctx_.get(), md, &len) != 1) fail("sha256: OpenSSL digest final failed");
    static constexpr char digits[] = "0123456789abcdef";
    std::string s;
    for (unsigned int i = 0; i < len; ++i) {
      s += digits[md[i] >> 4];
      s += digits[md[i] & 15];
    }
    return s;
  }

 private:
  std::unique_ptr<EVP_MD_CTX, void (*)(EVP_MD_CTX*)> ctx_;
};

}  // namespace

std::string sha256_hex(std::string_view bytes) {
  Sha256 h;
  h.update(bytes.data(), bytes.size());
  return h.hex();
}

std::string sha256_file(const std::filesystem::path& path, Progress* progress) {
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) fail("{}: cannot open for hashing", path.string());
  Sha256 h;
  std::vector<unsigned char> buf(size_t{4} << 20);
  for (;;) {
    const size_t n = std::fread(buf.data(), 1, buf.size(), f.get());
    if (n > 0) h.update(buf.data(), n);
    if (progress != nullptr) progress->advance(static_cast<int64_t>(n));
    if (n < buf.size()) {
      if (std::ferror(f.get())) fail("{}: read error while hashing", path.string());
      break;
    }
  }
  return h.hex();
}

}  // namespace navee
