// Heap-allocation counter for tests: include in exactly one .cc of a test executable.
//
// It replaces malloc & co. (forwarding to glibc's __libc_* entry points) and counts calls
// while counting is on; Eigen allocates with malloc and operator new ends in malloc, so every
// heap allocation is seen. Under AddressSanitizer (which owns malloc) only the global
// operator new and new[] are replaced (Eigen's allocations are then not seen).
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

namespace alloc_counter {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
int* volatile g_sink = nullptr;  // keeps the test allocation from being optimised away
void Count() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace alloc_counter

#if defined(__SANITIZE_ADDRESS__)
// operator new is malloc-based here, so free() in operator delete matches it; GCC cannot see
// that across the replacement.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  alloc_counter::Count();
  if (void* p = std::malloc(n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void* operator new[](std::size_t n) {
  alloc_counter::Count();
  if (void* p = std::malloc(n)) return p;
  throw std::bad_alloc();
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
#else
extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
void* malloc(size_t n) noexcept {
  alloc_counter::Count();
  return __libc_malloc(n);
}
void* calloc(size_t n, size_t s) noexcept {
  alloc_counter::Count();
  return __libc_calloc(n, s);
}
void* realloc(void* p, size_t n) noexcept {
  alloc_counter::Count();
  return __libc_realloc(p, n);
}
void* memalign(size_t a, size_t n) noexcept {
  alloc_counter::Count();
  return __libc_memalign(a, n);
}
void* aligned_alloc(size_t a, size_t n) noexcept {
  alloc_counter::Count();
  return __libc_memalign(a, n);
}
int posix_memalign(void** p, size_t a, size_t n) noexcept {
  alloc_counter::Count();
  *p = __libc_memalign(a, n);
  return *p != nullptr ? 0 : 12;  // ENOMEM
}
}
#endif

namespace alloc_counter {

inline void Start() {
  g_allocations = 0;
  g_counting = true;
}
// Number of allocations since Start().
inline long Stop() {
  g_counting = false;
  return g_allocations.load();
}

}  // namespace alloc_counter
