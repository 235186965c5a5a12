// The launch flags Chromium needs on this closed network (without the background-networking
// ones its connections are refused); each launch also gets a fresh, empty profile.
export const CHROMIUM_ARGS = [
  "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-quic",
  "--no-first-run", "--disable-component-update", "--disable-sync",
];
