// The page's one way to fetch a file of the served bake: a response that is not OK is an
// error naming the URL, what it is and the HTTP status (shown on the page by main.js).
export async function fetchOk(url, kind) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${url}: ${kind} not found (HTTP ${response.status})`);
  return response;
}
