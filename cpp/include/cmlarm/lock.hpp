// Thread safety of shared objects: a Cml whose blocks change while other threads plan on it, a
// Controller that several threads reach with. Readers share, writers exclude; a thread that already
// holds an object's lock (a public reader called from another public method) does not take it again.
#pragma once

#include <shared_mutex>

namespace cmlarm {

/// A shared mutex that a value type can hold: copies and assignments get a fresh, unlocked mutex
/// (they copy the object's data, not who holds its lock).
class ObjectMutex {
 public:
  ObjectMutex() = default;
  ObjectMutex(const ObjectMutex&) {}
  ObjectMutex& operator=(const ObjectMutex&) { return *this; }
  std::shared_mutex& get() { return m_; }

 private:
  std::shared_mutex m_;
};

namespace detail {
/// The object whose lock this thread holds (outermost lock only), so that nested calls do not re-lock.
inline thread_local const void* held_object = nullptr;

/// A lock of `owner`'s mutex, shared (readers) or exclusive (writers), unless this thread already holds it.
template <bool Exclusive>
class ObjectLock {
 public:
  ObjectLock(const void* owner, ObjectMutex& m) : owner_(owner), m_(m), take_(held_object != owner) {
    if (!take_) return;
    if constexpr (Exclusive)
      m_.get().lock();
    else
      m_.get().lock_shared();
    prev_ = held_object;
    held_object = owner_;
  }
  ~ObjectLock() {
    if (!take_) return;
    held_object = prev_;
    if constexpr (Exclusive)
      m_.get().unlock();
    else
      m_.get().unlock_shared();
  }
  ObjectLock(const ObjectLock&) = delete;
  ObjectLock& operator=(const ObjectLock&) = delete;

 private:
  const void* owner_;
  ObjectMutex& m_;
  bool take_;
  const void* prev_ = nullptr;
};
}  // namespace detail

/// Shared (reader) lock of `owner`'s mutex, unless this thread already holds it.
using ReadLock = detail::ObjectLock<false>;
/// Exclusive (writer) lock of `owner`'s mutex, unless this thread already holds it.
using WriteLock = detail::ObjectLock<true>;

}  // namespace cmlarm
