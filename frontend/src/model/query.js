/** The library's filters ↔ the API's query parameters (and the page URL's). */

export const FILTER_KEYS = ["search", "genre", "performer", "tag", "min_duration", "max_duration", "ordering"];

/** The library's sort orders: the API's `ordering` values (the first is the default). */
export const ORDERINGS = ["-created_at", "created_at", "title", "-title", "-duration_s", "duration_s", "-capture_date", "performer_romanized"];

export function filtersToParams(filters, page = 1) {
  const params = new URLSearchParams();
  for (const key of FILTER_KEYS) {
    const v = (filters[key] ?? "").toString().trim();
    if (v && !(key === "ordering" && v === ORDERINGS[0])) params.set(key, v);
  }
  if (page > 1) params.set("page", String(page));
  return params;
}

export function paramsToFilters(search) {
  const params = new URLSearchParams(search);
  const filters = {};
  for (const key of FILTER_KEYS) filters[key] = params.get(key) || "";
  const page = Math.max(1, parseInt(params.get("page") || "1", 10) || 1);
  return { filters, page };
}

export function pageCount(count, pageSize) {
  return Math.max(1, Math.ceil(count / pageSize));
}

export function formatDuration(seconds) {
  if (!Number.isFinite(seconds)) return "–";
  const m = Math.floor(seconds / 60);
  const s = seconds - m * 60;
  return m ? `${m}:${s.toFixed(1).padStart(4, "0")}` : `${s.toFixed(1)} s`;
}

export function formatBytes(n) {
  if (n < 1024) return `${n} B`;
  if (n < 1024 ** 2) return `${(n / 1024).toFixed(1)} KiB`;
  if (n < 1024 ** 3) return `${(n / 1024 ** 2).toFixed(1)} MiB`;
  return `${(n / 1024 ** 3).toFixed(2)} GiB`;
}
