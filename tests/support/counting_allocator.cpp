#include "counting_allocator.hpp"

#include <cstdlib>
#include <new>

// Plain thread_locals with constant initialisers: static TLS in the executable, so the
// malloc hooks can read them without allocating.
namespace {
thread_local bool t_counting = false;
thread_local long t_allocations = 0;
inline void note() {
  if (t_counting) ++t_allocations;
}
}  // namespace

namespace springbok::testing {
void count_allocations(bool on) { t_counting = on; }
long allocations() { return t_allocations; }
void reset_allocations() { t_allocations = 0; }
}  // namespace springbok::testing

#if defined(__SANITIZE_ADDRESS__)
namespace springbok::testing {
bool counts_malloc() { return false; }
}
namespace {
void* raw_malloc(std::size_t n) { return std::malloc(n); }
}  // namespace
#else
// glibc's own entry points: the interposed malloc below counts and forwards to them,
// and operator new allocates through them so that one new is counted once.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  note();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
}
namespace springbok::testing {
bool counts_malloc() { return true; }
}
namespace {
void* raw_malloc(std::size_t n) { return __libc_malloc(n); }
}  // namespace
#endif

// The replacements pair malloc with free; GCC cannot see that they replace the global
// pair and warns about free() on new's pointer.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  note();
  if (void* p = raw_malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, std::align_val_t align) {
  note();
  const std::size_t a = static_cast<std::size_t>(align);
  if (void* p = std::aligned_alloc(a, (n + a - 1) / a * a)) return p;  // not counted again: aligned_alloc is not hooked
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t align) { return operator new(n, align); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop
