/* How sim/data/rcp14.bin was made (run once on an AVX-512 CPU; not part of the build).
 *
 * VRCP14SD's result for a positive normal double depends only on the top 16 bits of its
 * mantissa (checked by flipping the 36 low bits of random inputs: no change), and its result
 * has 16 mantissa bits. The table holds, for each 16-bit prefix i, the 16 result mantissa bits
 * of rcp14(1 + i/2^16) as little-endian u16. The result's exponent is -e for i == 0 and
 * -e - 1 otherwise (e = the input's unbiased exponent).
 *
 *   gcc -O2 -mavx512f rcp14_gen.c -o rcp14_gen && ./rcp14_gen > rcp14.bin
 */
#include <immintrin.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

int main(void) {
    for (uint64_t i = 0; i < 65536; i++) {
        uint64_t bits = 0x3FF0000000000000ull | (i << 36);
        double b, r;
        memcpy(&b, &bits, 8);
        __m128d v = _mm_set_sd(b);
        r = _mm_cvtsd_f64(_mm_rcp14_sd(v, v));
        memcpy(&bits, &r, 8);
        uint16_t m = (uint16_t)((bits >> 36) & 0xFFFF);
        fwrite(&m, 2, 1, stdout);
    }
    return 0;
}
