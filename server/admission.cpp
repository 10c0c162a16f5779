#include "server/admission.h"

namespace shadelab::server {

bool MemoryBudget::try_acquire(std::uint64_t bytes) {
    const std::uint64_t retained = retained_ ? retained_() : 0;
    std::uint64_t current = admitted_.load();
    for (;;) {
        if (bytes > capacity_ || current + retained > capacity_ - bytes) return false;
        if (admitted_.compare_exchange_weak(current, current + bytes)) return true;
    }
}

void MemoryBudget::release(std::uint64_t bytes) noexcept { admitted_.fetch_sub(bytes); }

std::uint64_t MemoryBudget::used() const {
    return admitted_.load() + (retained_ ? retained_() : 0);
}

}  // namespace shadelab::server
