// The dashboard's HTTP API (same origin, JSON). Every call resolves to {status, body}; a request
// that got no answer resolves to status 0 with body.error saying why, so callers show one message
// either way.

export async function api(method, path, body) {
  const init = { method, headers: { Accept: 'application/json' }, credentials: 'same-origin' };
  if (body !== undefined) {
    init.headers['Content-Type'] = 'application/json';
    init.body = JSON.stringify(body);
  }
  let res;
  try {
    res = await fetch(path, init);
  } catch (err) {
    return { status: 0, body: { error: `no answer from the dashboard (${err.message})` } };
  }
  let parsed = null;
  const text = await res.text().catch(() => '');
  try {
    parsed = text ? JSON.parse(text) : {};
  } catch {
    parsed = { error: text.trim().slice(0, 200) || res.statusText };
  }
  return { status: res.status, body: parsed ?? {} };
}

export const getSession = () => api('GET', '/api/session');
export const login = (user, password) => api('POST', '/api/login', { user, password });
export const logout = () => api('POST', '/api/logout', {});
export const control = (action) => api('POST', '/api/ctl', { action });
export const health = () => api('GET', '/healthz');
