#pragma once
/// \file
/// The PNG encoder's fast DEFLATE coder (RFC 1951), for PNG level 1: the filtered rows are cut
/// into bands that are coded independently (on an executor's workers) and joined into one
/// DEFLATE stream. Each band is one block with its own Huffman codes (dynamic, BTYPE 2) over
/// literals and runs: a byte repeated three times or more after itself is a match at distance 1
/// (length 3..258), the only match it looks for, so there is no hash table and no search. A band
/// that would not shrink is stored (BTYPE 0). Every band but the last ends with an empty stored
/// block (what zlib's Z_SYNC_FLUSH writes), so it ends on a byte boundary and the next band's
/// bytes follow it; the last band's block is final (BFINAL). Literal/length codes are at most 14 bits (so
/// four literals make one 64-bit write; lengths limited by halving the counts until the tree fits), and ties are broken by symbol number, so
/// the bytes depend on the data only.

#include <cstddef>
#include <cstdint>

namespace shadelab::api {

/// The room deflate_band_runs needs for `size` bytes.
std::size_t deflate_band_bound(std::size_t size);

/// Writes the DEFLATE blocks of `size` bytes at `data` to `out` (deflate_band_bound(size) bytes
/// of room; see the file comment) and returns their length: the final block when `last`, else
/// blocks that end byte-aligned. `runs`: scratch of size / 2 + 2 entries.
std::size_t deflate_band_runs(const std::uint8_t* data, std::size_t size, bool last,
                              std::uint8_t* out, std::uint32_t* runs);

}  // namespace shadelab::api
