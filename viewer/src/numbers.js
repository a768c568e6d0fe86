// Fast, exact parsing of plain decimals ("-0.219999999", "12", "3.5"), the
// form deixis writes, straight from a line without making substrings: the
// digits form an integer M < 2^53 and the value is M / 10^k, one correctly
// rounded division of two exact doubles, so the result is the double that
// Number() gives. Anything else (an exponent, more than 15 digits, text)
// returns undefined and the caller falls back to Number().
const POW10 = [1, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15];

export function plainDecimal(s, start, end) {
  let i = start;
  let neg = false;
  if (i < end && (s.charCodeAt(i) === 45 || s.charCodeAt(i) === 43)) { neg = s.charCodeAt(i) === 45; ++i; }
  let m = 0, digits = 0, frac = -1;
  for (; i < end; ++i) {
    const c = s.charCodeAt(i);
    if (c >= 48 && c <= 57) { m = m * 10 + (c - 48); ++digits; if (frac >= 0) ++frac; }
    else if (c === 46 && frac < 0) frac = 0;
    else return undefined;
  }
  if (digits === 0 || digits > 15) return undefined;
  const v = frac > 0 ? m / POW10[frac] : m;
  return neg ? -v : v;
}
