-- Drive mgfe-lsp from headless Neovim (0.7 and later) and print what the editor got.
--
-- MGFE_E2E (JSON): {"cmd": [...], "hover": [line, col], "definition": [line, col],
--                   "rename": [line, col, "new name"]} (0-based LSP positions).
-- Prints one JSON object per line: diagnostics, hover, definition, renamed (the buffer after
-- the rename was applied by Neovim itself), then "OK". Any failure prints "ERROR: ..." and
-- exits 1; an uncaught error would leave headless nvim hanging, so everything is guarded.
local function out(s) io.stdout:write(s .. "\n") end
local new_api = vim.fn.has("nvim-0.11") == 1
local function call(client, name, ...)
  if new_api then return client[name](client, ...) end
  return client[name](...)
end

local function main()
  local cfg = vim.fn.json_decode(os.getenv("MGFE_E2E"))
  local file = vim.fn.fnamemodify(vim.fn.argv(0), ":p")
  vim.cmd("edit " .. vim.fn.fnameescape(file))
  local bufnr = vim.api.nvim_get_current_buf()
  vim.bo[bufnr].filetype = "mgf"

  local published = false
  local orig = vim.lsp.handlers["textDocument/publishDiagnostics"]
  vim.lsp.handlers["textDocument/publishDiagnostics"] = function(err, result, ctx, c)
    orig(err, result, ctx, c)
    if result and vim.uri_to_bufnr(result.uri) == bufnr then published = true end
  end
  local config = { name = "mgfe", cmd = cfg.cmd, root_dir = vim.fn.fnamemodify(file, ":h") }
  local client_id
  if vim.lsp.start then
    client_id = vim.lsp.start(config, { bufnr = bufnr })
  else
    client_id = vim.lsp.start_client(config)
    if client_id then vim.lsp.buf_attach_client(bufnr, client_id) end
  end
  if not client_id then error("could not start the language server") end
  local timeout = tonumber(os.getenv("LSP_TIMEOUT_MS") or "20000")
  local function gone()
    local c = vim.lsp.get_client_by_id(client_id)
    return c == nil or call(c, "is_stopped")
  end
  if not vim.wait(timeout, function() return published or gone() end, 20) then
    error("timed out waiting for publishDiagnostics")
  end
  local client = vim.lsp.get_client_by_id(client_id)
  if not client or not published then error("language server exited") end
  local diags = {}
  for _, d in ipairs(vim.diagnostic.get(bufnr)) do
    table.insert(diags, { lnum = d.lnum, col = d.col, code = d.code or (d.user_data and
      d.user_data.lsp and d.user_data.lsp.code), severity = d.severity, message = d.message })
  end
  out(vim.fn.json_encode({ diagnostics = diags }))

  local function at(pos)
    return { textDocument = { uri = vim.uri_from_bufnr(bufnr) },
             position = { line = pos[1], character = pos[2] } }
  end
  local function request(method, params)
    local resp, err = call(client, "request_sync", method, params, timeout, bufnr)
    if not resp then error(method .. " failed: " .. tostring(err)) end
    if resp.err then error(method .. " error: " .. vim.fn.json_encode(resp.err)) end
    return resp.result
  end
  local hover = request("textDocument/hover", at(cfg.hover))
  out(vim.fn.json_encode({ hover = hover and hover.contents.value or vim.NIL }))
  local def = request("textDocument/definition", at(cfg.definition))
  if def and def[1] then def = def[1] end
  out(vim.fn.json_encode({ definition = def or vim.NIL }))
  local params = at(cfg.rename)
  params.newName = cfg.rename[3]
  local edit = request("textDocument/rename", params)
  if not edit then error("rename answered nothing") end
  vim.lsp.util.apply_workspace_edit(edit, client.offset_encoding or "utf-16")
  out(vim.fn.json_encode({ renamed = vim.api.nvim_buf_get_lines(bufnr, 0, -1, false),
                           files = vim.tbl_count(edit.changes or {}) }))
  call(client, "stop")
  vim.wait(2000, function() return call(client, "is_stopped") end, 20)
  out("OK")
end

local ok, err = pcall(main)
if ok then vim.cmd("qall!") else out("ERROR: " .. tostring(err)); vim.cmd("cquit 1") end
