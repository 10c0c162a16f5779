#include "api/png_run_deflate.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace shadelab::api {

namespace {

// ---- DEFLATE's tables (RFC 1951, 3.2.5 and 3.2.7) ---------------------------------------------

constexpr int kLiteralCodes = 286;  // 0..255 literals, 256 end of block, 257..285 lengths
constexpr int kEndOfBlock = 256;
constexpr int kMaxBits = 15;
/// The literal/length code's longest code: 14 bits (DEFLATE allows 15), so four literals and the
/// bits pending in the writer fit one 64-bit write.
constexpr int kMaxLiteralBits = 14;
constexpr int kMaxRun = 258;

constexpr std::array<int, 29> kLengthBase = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,
                                             15, 17, 19, 23, 27, 31, 35, 43, 51,  59,
                                             67, 83, 99, 115, 131, 163, 195, 227, 258};
constexpr std::array<int, 29> kLengthExtra = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                              2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
/// The order code-length code lengths are written in.
constexpr std::array<int, 19> kCodeLengthOrder = {16, 17, 18, 0, 8,  7, 9,  6, 10, 5,
                                                  11, 4,  12, 3, 13, 2, 14, 1, 15};

/// The length code (0..28, symbol 257 + it) of a match of `length` (3..258).
constexpr std::array<std::uint8_t, kMaxRun + 1> kLengthCode = [] {
    std::array<std::uint8_t, kMaxRun + 1> t{};
    for (int c = 0; c < 29; ++c) {
        const int end = c == 28 ? 259 : kLengthBase[static_cast<std::size_t>(c) + 1];
        for (int l = kLengthBase[static_cast<std::size_t>(c)]; l < end && l <= kMaxRun; ++l)
            t[static_cast<std::size_t>(l)] = static_cast<std::uint8_t>(c);
    }
    // 258 has a code of its own (28) rather than 227 + 31 (27 with extra 31).
    t[258] = 28;
    return t;
}();

/// Writes bits least significant first, as DEFLATE packs them. Each put stores eight bytes and
/// advances by the whole bytes written (no branch), so the buffer needs 8 bytes of slack.
class BitWriter {
public:
    explicit BitWriter(std::uint8_t* out) : p_(out) {}
    /// `count` <= 57 bits of `bits` (fewer than 8 are pending before a put).
    [[gnu::always_inline]] void put(std::uint64_t bits, int count) {
        acc_ |= static_cast<std::uint64_t>(bits) << n_;
        n_ += count;
        store(acc_);
        const int bytes = n_ >> 3;
        p_ += bytes;
        acc_ >>= 8 * bytes;  // bytes <= 7
        n_ &= 7;
    }
    /// Pads with zero bits to a byte boundary (the pending bits are already stored).
    void align() {
        if (n_ > 0) ++p_;
        acc_ = 0;
        n_ = 0;
    }
    [[nodiscard]] std::uint8_t* position() const { return p_; }

private:
    [[gnu::always_inline]] void store(std::uint64_t v) {
        if constexpr (std::endian::native == std::endian::little) {
            std::memcpy(p_, &v, 8);
        } else {
            for (int i = 0; i < 8; ++i) p_[i] = static_cast<std::uint8_t>(v >> (8 * i));
        }
    }
    std::uint8_t* p_;
    std::uint64_t acc_ = 0;  // the bits not yet past p_ (fewer than 8 after a put)
    int n_ = 0;
};

/// Code lengths of a Huffman code for `freq` (n symbols), none longer than max_bits: symbols
/// with a zero count get no code; at least two symbols get one (a lone symbol is paired with the
/// lowest unused one, so every code is complete). The tree is built by the two-queue method over
/// the symbols sorted by (count, symbol); when it is too deep the counts are halved (rounding
/// up) and it is built again.
void huffman_lengths(const std::uint32_t* freq, int n, int max_bits, std::uint8_t* lengths) {
    std::array<std::uint32_t, kLiteralCodes> f{};
    std::copy(freq, freq + n, f.begin());
    int used = 0;
    for (int s = 0; s < n; ++s) used += f[static_cast<std::size_t>(s)] != 0 ? 1 : 0;
    for (int s = 0; used < 2 && s < n; ++s)
        if (f[static_cast<std::size_t>(s)] == 0) {
            f[static_cast<std::size_t>(s)] = 1;
            ++used;
        }
    std::fill(lengths, lengths + n, 0);
    for (;;) {
        // Leaves sorted by (count, symbol), then internal nodes in the order they are made.
        std::array<int, kLiteralCodes> leaf{};
        int m = 0;
        for (int s = 0; s < n; ++s)
            if (f[static_cast<std::size_t>(s)] != 0) leaf[static_cast<std::size_t>(m++)] = s;
        std::sort(leaf.begin(), leaf.begin() + m, [&f](int a, int b) {
            const auto fa = f[static_cast<std::size_t>(a)], fb = f[static_cast<std::size_t>(b)];
            return fa != fb ? fa < fb : a < b;
        });
        // Nodes 0..m-1 the leaves (in sorted order), m.. the internal ones.
        std::array<std::uint64_t, 2 * kLiteralCodes> weight{};
        std::array<int, 2 * kLiteralCodes> parent{};
        for (int i = 0; i < m; ++i)
            weight[static_cast<std::size_t>(i)] = f[static_cast<std::size_t>(leaf[static_cast<std::size_t>(i)])];
        int next_leaf = 0, next_node = m, made = m;
        const auto take = [&]() {
            // The lighter of the next leaf and the next internal node (leaves first on ties).
            if (next_leaf < m && (next_node >= made || weight[static_cast<std::size_t>(next_leaf)] <=
                                                           weight[static_cast<std::size_t>(next_node)]))
                return next_leaf++;
            return next_node++;
        };
        while (made < 2 * m - 1) {
            const int a = take();
            const int b = take();
            weight[static_cast<std::size_t>(made)] =
                weight[static_cast<std::size_t>(a)] + weight[static_cast<std::size_t>(b)];
            parent[static_cast<std::size_t>(a)] = made;
            parent[static_cast<std::size_t>(b)] = made;
            ++made;
        }
        // Depths from the root (the last node) down: a parent is made after its children.
        std::array<int, 2 * kLiteralCodes> depth{};
        depth[static_cast<std::size_t>(made - 1)] = 0;
        int deepest = 0;
        for (int i = made - 2; i >= 0; --i) {
            depth[static_cast<std::size_t>(i)] = depth[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])] + 1;
            if (i < m) deepest = std::max(deepest, depth[static_cast<std::size_t>(i)]);
        }
        if (deepest <= max_bits) {
            for (int i = 0; i < m; ++i)
                lengths[leaf[static_cast<std::size_t>(i)]] =
                    static_cast<std::uint8_t>(depth[static_cast<std::size_t>(i)]);
            return;
        }
        for (int s = 0; s < n; ++s)
            if (f[static_cast<std::size_t>(s)] != 0)
                f[static_cast<std::size_t>(s)] = (f[static_cast<std::size_t>(s)] + 1) / 2;
    }
}

/// Canonical codes (RFC 1951, 3.2.2) for `lengths`, bit-reversed for the LSB-first writer.
void canonical_codes(const std::uint8_t* lengths, int n, std::uint32_t* codes) {
    std::array<int, kMaxBits + 1> count{};
    for (int s = 0; s < n; ++s) ++count[lengths[s]];
    count[0] = 0;
    std::array<std::uint32_t, kMaxBits + 2> next{};
    std::uint32_t code = 0;
    for (int bits = 1; bits <= kMaxBits; ++bits) {
        code = (code + static_cast<std::uint32_t>(count[static_cast<std::size_t>(bits) - 1])) << 1;
        next[static_cast<std::size_t>(bits)] = code;
    }
    for (int s = 0; s < n; ++s) {
        const int len = lengths[s];
        if (len == 0) {
            codes[s] = 0;
            continue;
        }
        std::uint32_t c = next[static_cast<std::size_t>(len)]++;
        std::uint32_t reversed = 0;
        for (int i = 0; i < len; ++i) {
            reversed = (reversed << 1) | (c & 1u);
            c >>= 1;
        }
        codes[s] = reversed;
    }
}

/// The first position j >= from (from >= 1) at which a run starts: data[j − 1] == data[j] ==
/// data[j + 1] == data[j + 2] (j + 2 < size), sixteen positions at a time; size when none.
std::size_t next_run_start(const std::uint8_t* d, std::size_t from, std::size_t size) {
    std::size_t j = from;
#if defined(__SSE2__)
    while (j + 18 <= size) {
        const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(d + j - 1));
        const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(d + j));
        const __m128i c = _mm_loadu_si128(reinterpret_cast<const __m128i*>(d + j + 1));
        const __m128i e = _mm_loadu_si128(reinterpret_cast<const __m128i*>(d + j + 2));
        const int m = _mm_movemask_epi8(
            _mm_and_si128(_mm_and_si128(_mm_cmpeq_epi8(a, b), _mm_cmpeq_epi8(a, c)),
                          _mm_cmpeq_epi8(a, e)));
        if (m != 0) return j + static_cast<std::size_t>(std::countr_zero(static_cast<unsigned>(m)));
        j += 16;
    }
#endif
    for (; j + 2 < size; ++j)
        if (d[j - 1] == d[j] && d[j] == d[j + 1] && d[j] == d[j + 2]) return j;
    return size;
}

/// How many bytes from j on equal b, at most `limit`.
std::size_t run_length(const std::uint8_t* d, std::size_t j, std::size_t limit, std::uint8_t b) {
    std::size_t r = 0;
#if defined(__SSE2__)
    const __m128i pattern = _mm_set1_epi8(static_cast<char>(b));
    while (r + 16 <= limit) {
        const int m = _mm_movemask_epi8(
            _mm_cmpeq_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(d + j + r)), pattern));
        if (m != 0xffff)
            return r + static_cast<std::size_t>(std::countr_one(static_cast<unsigned>(m)));
        r += 16;
    }
#endif
    while (r < limit && d[j + r] == b) ++r;
    return r;
}

/// The band's runs: every byte is a literal unless it continues a run of three or more copies
/// of the byte before it (at most kMaxRun, taken greedily). Writes the runs as (start, length)
/// pairs to `runs` and returns how many; counts the literals in `freq` (four tables summed, so
/// equal bytes in a row do not wait on one counter) and the runs' length codes.
std::size_t find_runs(const std::uint8_t* d, std::size_t size, std::uint32_t* runs,
                      std::uint32_t* freq) {
    std::array<std::array<std::uint32_t, 256>, 4> h{};
    std::size_t count = 0, i = 0;
    while (i < size) {
        const std::size_t j = next_run_start(d, i + 1, size);  // literals [i, j)
        std::size_t k = i;
        for (; k + 4 <= j; k += 4) {
            ++h[0][d[k]];
            ++h[1][d[k + 1]];
            ++h[2][d[k + 2]];
            ++h[3][d[k + 3]];
        }
        for (; k < j; ++k) ++h[0][d[k]];
        if (j >= size) break;
        const std::size_t length =
            run_length(d, j, std::min(size - j, static_cast<std::size_t>(kMaxRun)), d[j - 1]);
        runs[2 * count] = static_cast<std::uint32_t>(j);
        runs[2 * count + 1] = static_cast<std::uint32_t>(length);
        ++count;
        ++freq[257 + kLengthCode[length]];
        i = j + length;
    }
    for (int b = 0; b < 256; ++b) freq[b] += h[0][static_cast<std::size_t>(b)] + h[1][static_cast<std::size_t>(b)] + h[2][static_cast<std::size_t>(b)] + h[3][static_cast<std::size_t>(b)];
    return count;
}

/// A stored block (BTYPE 0) of `size` <= 65535 bytes at a byte boundary.
std::uint8_t* stored_block(std::uint8_t* p, const std::uint8_t* data, std::size_t size, bool final) {
    p[0] = final ? 1 : 0;  // BFINAL, BTYPE 00, then the padding to the byte boundary
    p[1] = static_cast<std::uint8_t>(size);
    p[2] = static_cast<std::uint8_t>(size >> 8);
    p[3] = static_cast<std::uint8_t>(~size);
    p[4] = static_cast<std::uint8_t>(~size >> 8);
    if (size > 0) std::memcpy(p + 5, data, size);
    return p + 5 + size;
}

}  // namespace

std::size_t deflate_band_bound(std::size_t size) {
    // The stored form (5 bytes a 65535-byte block, the empty closing block) or the Huffman form:
    // at most 15 bits a literal and 15 + 5 + 1 a run of three or more, the header (under 600
    // bytes: 288 code lengths of at most 14 bits and the rest), the end, and the writer's slack.
    return std::max(size + 5 * ((size + 65534) / 65535 + 2), 2 * size + 1024) + 16;
}

std::size_t deflate_band_runs(const std::uint8_t* data, std::size_t size, bool last,
                              std::uint8_t* out, std::uint32_t* runs) {
    // The stored form's size bounds what is worth keeping.
    const std::size_t stored_size = size + 5 * std::max<std::size_t>(1, (size + 65534) / 65535) +
                                    (last ? 0 : 5);
    std::array<std::uint32_t, kLiteralCodes> freq{};
    const std::size_t run_count_total = find_runs(data, size, runs, freq.data());
    freq[kEndOfBlock] = 1;

    // The two codes: literals/lengths from the counts, distances two codes of one bit (only
    // distance 1, code 0, is used; two make the code complete).
    std::array<std::uint8_t, kLiteralCodes> lit_len{};
    huffman_lengths(freq.data(), kLiteralCodes, kMaxLiteralBits, lit_len.data());
    std::array<std::uint32_t, kLiteralCodes> lit_code{};
    canonical_codes(lit_len.data(), kLiteralCodes, lit_code.data());
    int hlit = kLiteralCodes;
    while (hlit > 257 && lit_len[static_cast<std::size_t>(hlit) - 1] == 0) --hlit;
    constexpr int hdist = 2;

    // The code lengths of both codes as one sequence, run-length coded with 16, 17, 18.
    std::array<std::uint8_t, kLiteralCodes + hdist> lengths{};
    std::copy(lit_len.begin(), lit_len.begin() + hlit, lengths.begin());
    lengths[static_cast<std::size_t>(hlit)] = 1;
    lengths[static_cast<std::size_t>(hlit) + 1] = 1;
    const int total = hlit + hdist;
    std::array<std::uint8_t, kLiteralCodes + hdist> cl_symbol{};
    std::array<std::uint8_t, kLiteralCodes + hdist> cl_extra{};
    int cl_count = 0;
    std::array<std::uint32_t, 19> cl_freq{};
    for (int i = 0; i < total;) {
        const std::uint8_t v = lengths[static_cast<std::size_t>(i)];
        int run = 1;
        while (i + run < total && lengths[static_cast<std::size_t>(i + run)] == v) ++run;
        i += run;
        const auto emit = [&](int symbol, int extra) {
            cl_symbol[static_cast<std::size_t>(cl_count)] = static_cast<std::uint8_t>(symbol);
            cl_extra[static_cast<std::size_t>(cl_count)] = static_cast<std::uint8_t>(extra);
            ++cl_count;
            ++cl_freq[static_cast<std::size_t>(symbol)];
        };
        if (v == 0) {
            while (run >= 11) {
                const int r = std::min(run, 138);
                emit(18, r - 11);
                run -= r;
            }
            if (run >= 3) {
                emit(17, run - 3);
                run = 0;
            }
            for (; run > 0; --run) emit(0, 0);
        } else {
            emit(v, 0);
            --run;
            while (run >= 3) {
                const int r = std::min(run, 6);
                emit(16, r - 3);
                run -= r;
            }
            for (; run > 0; --run) emit(v, 0);
        }
    }
    std::array<std::uint8_t, 19> cl_len{};
    huffman_lengths(cl_freq.data(), 19, 7, cl_len.data());
    std::array<std::uint32_t, 19> cl_code{};
    canonical_codes(cl_len.data(), 19, cl_code.data());
    int hclen = 19;
    while (hclen > 4 && cl_len[static_cast<std::size_t>(kCodeLengthOrder[static_cast<std::size_t>(hclen) - 1])] == 0)
        --hclen;

    // A match's code, extra bits and distance code (code 0 of the distance code: one 0 bit) as
    // one write, per length.
    std::array<std::uint32_t, kMaxRun + 1> run_bits{};
    std::array<std::uint8_t, kMaxRun + 1> run_count{};
    for (int l = 3; l <= kMaxRun; ++l) {
        const int c = kLengthCode[static_cast<std::size_t>(l)];
        const int sym = 257 + c;
        const int len = lit_len[static_cast<std::size_t>(sym)];
        const int extra = kLengthExtra[static_cast<std::size_t>(c)];
        run_bits[static_cast<std::size_t>(l)] =
            lit_code[static_cast<std::size_t>(sym)] |
            (static_cast<std::uint32_t>(l - kLengthBase[static_cast<std::size_t>(c)]) << len);
        run_count[static_cast<std::size_t>(l)] = static_cast<std::uint8_t>(len + extra + 1);
    }

    BitWriter w(out);
    w.put(last ? 1u : 0u, 1);  // BFINAL
    w.put(2, 2);               // BTYPE 10: dynamic Huffman codes
    w.put(static_cast<std::uint32_t>(hlit - 257), 5);
    w.put(static_cast<std::uint32_t>(hdist - 1), 5);
    w.put(static_cast<std::uint32_t>(hclen - 4), 4);
    for (int i = 0; i < hclen; ++i)
        w.put(cl_len[static_cast<std::size_t>(kCodeLengthOrder[static_cast<std::size_t>(i)])], 3);
    static constexpr std::array<int, 19> kClExtraBits = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
                                                         0, 0, 0, 0, 0, 0, 2, 3, 7};
    for (int i = 0; i < cl_count; ++i) {
        const int s = cl_symbol[static_cast<std::size_t>(i)];
        w.put(cl_code[static_cast<std::size_t>(s)], cl_len[static_cast<std::size_t>(s)]);
        if (kClExtraBits[static_cast<std::size_t>(s)] > 0)
            w.put(cl_extra[static_cast<std::size_t>(i)], kClExtraBits[static_cast<std::size_t>(s)]);
    }
    // Literals four to a write (4 x 14 bits and at most 7 pending fit 64), then each run.
    std::array<std::uint32_t, 256> lit{};  // code | length << 16
    for (int b = 0; b < 256; ++b)
        lit[static_cast<std::size_t>(b)] =
            lit_code[static_cast<std::size_t>(b)] | (std::uint32_t(lit_len[static_cast<std::size_t>(b)]) << 16);
    const auto literals = [&](std::size_t from, std::size_t to) {
        std::size_t k = from;
        for (; k + 4 <= to; k += 4) {
            const std::uint32_t e0 = lit[data[k]], e1 = lit[data[k + 1]];
            const std::uint32_t e2 = lit[data[k + 2]], e3 = lit[data[k + 3]];
            const int n0 = static_cast<int>(e0 >> 16), n1 = static_cast<int>(e1 >> 16);
            const int n2 = static_cast<int>(e2 >> 16), n3 = static_cast<int>(e3 >> 16);
            const std::uint64_t bits = std::uint64_t(e0 & 0xffff) |
                                       (std::uint64_t(e1 & 0xffff) << n0) |
                                       (std::uint64_t(e2 & 0xffff) << (n0 + n1)) |
                                       (std::uint64_t(e3 & 0xffff) << (n0 + n1 + n2));
            w.put(bits, n0 + n1 + n2 + n3);
        }
        for (; k < to; ++k) {
            const std::uint32_t e = lit[data[k]];
            w.put(e & 0xffff, static_cast<int>(e >> 16));
        }
    };
    std::size_t pos = 0;
    for (std::size_t r = 0; r < run_count_total; ++r) {
        const std::size_t start = runs[2 * r], length = runs[2 * r + 1];
        literals(pos, start);
        w.put(run_bits[length], run_count[length]);
        pos = start + length;
    }
    literals(pos, size);
    w.put(lit_code[kEndOfBlock], lit_len[kEndOfBlock]);
    if (!last) w.put(0, 3);  // an empty stored block: BFINAL 0, BTYPE 00, then aligned
    w.align();
    std::uint8_t* p = w.position();
    if (!last) {
        p[0] = 0x00;
        p[1] = 0x00;
        p[2] = 0xff;
        p[3] = 0xff;
        p += 4;
    }
    std::size_t written = static_cast<std::size_t>(p - out);
    if (written > stored_size) {
        // Incompressible (noise): stored blocks instead, the last one final when `last`.
        p = out;
        std::size_t offset = 0;
        do {
            const std::size_t n = std::min<std::size_t>(65535, size - offset);
            p = stored_block(p, data + offset, n, last && offset + n == size);
            offset += n;
        } while (offset < size);
        if (!last) p = stored_block(p, nullptr, 0, false);
        written = static_cast<std::size_t>(p - out);
    }
    return written;
}

}  // namespace shadelab::api
