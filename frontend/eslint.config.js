import js from "@eslint/js";
import globals from "globals";

export default [
  js.configs.recommended,
  {
    files: ["src/**/*.js"],
    languageOptions: {
      ecmaVersion: 2022,
      sourceType: "module",
      globals: { ...globals.browser },
    },
    rules: {
      "no-unused-vars": ["error", { argsIgnorePattern: "^_" }],
      eqeqeq: "error",
      "no-restricted-globals": [
        "error",
        { name: "fetch", message: "only src/api.js talks to the server" },
        { name: "XMLHttpRequest", message: "only src/api.js talks to the server" },
      ],
    },
  },
  {
    files: ["src/api.js"],
    rules: { "no-restricted-globals": "off" },
  },
  {
    files: ["src/model/**/*.js"],
    rules: {
      "no-restricted-globals": [
        "error",
        { name: "document", message: "model functions have no DOM" },
        { name: "window", message: "model functions have no DOM" },
        { name: "fetch", message: "only src/api.js talks to the server" },
      ],
    },
  },
  {
    files: ["test/**/*.js", "scripts/**/*.mjs", "eslint.config.js"],
    languageOptions: { ecmaVersion: 2022, sourceType: "module", globals: { ...globals.node } },
  },
];
