;;; eglot_lsp.el --- drive mgfe-lsp from Emacs eglot in batch mode  -*- lexical-binding: t -*-
;;
;; MGFE_E2E (JSON): {"cmd": [...], "hover": [line, col], "definition": [line, col],
;;                   "rename": [line, col, "new name"]} (0-based LSP positions).
;; Prints one JSON object per line (diagnostics as Flymake shows them, hover, definition, the
;; buffer after eglot applied the rename), then "OK"; on failure "ERROR: ..." and exit 1.
(require 'eglot)
(require 'json)
(require 'cl-lib)

;; A real major mode for MGF scenes (docs/server.md gives the same one).
(define-derived-mode mgf-mode prog-mode "MGF"
  "Major mode for MGF / MGFE scene files."
  (setq-local comment-start "# "))

(defun mgfe-e2e--out (obj)
  (princ (concat (if (stringp obj) obj (json-encode obj)) "\n")))

(defun mgfe-e2e--goto (pos)
  (goto-char (point-min))
  (forward-line (aref pos 0))
  (forward-char (aref pos 1)))

(defun mgfe-e2e--wait (pred timeout what)
  (let ((deadline (+ (float-time) timeout)))
    (while (and (not (funcall pred)) (< (float-time) deadline))
      (accept-process-output nil 0.05))
    (unless (funcall pred) (error "timed out waiting for %s" what))))

(defun mgfe-e2e--main ()
  (let* ((cfg (json-read-from-string (getenv "MGFE_E2E")))
         (cmd (append (alist-get 'cmd cfg) nil))
         (file (expand-file-name (car command-line-args-left)))
         (timeout (/ (string-to-number (or (getenv "LSP_TIMEOUT_MS") "20000")) 1000.0))
         (published nil))
    ;; The scene's folder is the project (not an enclosing repository), as eglot's own
    ;; transient projects are: eglot manages a buffer only if its project is the server's.
    (setq project-find-functions
          (list (lambda (_dir) (cons 'transient (file-name-directory file)))))
    (find-file file)
    (mgf-mode)
    (advice-add 'eglot-handle-notification :after
                (lambda (_server method &rest _)
                  (when (eq method 'textDocument/publishDiagnostics) (setq published t))))
    (eglot '(mgf-mode) (cons 'transient (file-name-directory file)) 'eglot-lsp-server cmd "mgf")
    (mgfe-e2e--wait (lambda () published) timeout "publishDiagnostics")
    (mgfe-e2e--wait (lambda () (eglot-current-server)) timeout "the server")
    (accept-process-output nil 0.3)  ; Flymake takes the pushed diagnostics on its next run
    (flymake-start)
    (accept-process-output nil 0.3)
    (mgfe-e2e--out
     `((diagnostics . ,(vconcat
                        (mapcar (lambda (d)
                                  `((line . ,(1- (line-number-at-pos (flymake-diagnostic-beg d))))
                                    (type . ,(format "%s" (flymake-diagnostic-type d)))
                                    (text . ,(flymake-diagnostic-text d))))
                                (flymake-diagnostics))))))
    (let ((server (eglot-current-server)))
      (mgfe-e2e--goto (alist-get 'hover cfg))
      (let ((h (jsonrpc-request server :textDocument/hover (eglot--TextDocumentPositionParams))))
        (mgfe-e2e--out `((hover . ,(plist-get (plist-get h :contents) :value)))))
      (mgfe-e2e--goto (alist-get 'definition cfg))
      (let* ((d (jsonrpc-request server :textDocument/definition
                                 (eglot--TextDocumentPositionParams)))
             (loc (if (vectorp d) (aref d 0) d)))
        (mgfe-e2e--out `((definition . ((uri . ,(plist-get loc :uri))
                                        (line . ,(plist-get (plist-get (plist-get loc :range)
                                                                       :start) :line)))))))
      (let ((r (alist-get 'rename cfg)))
        (mgfe-e2e--goto r)
        (eglot-rename (aref r 2)))
      (mgfe-e2e--out `((renamed . ,(vconcat (split-string (buffer-string) "\n")))))
      (eglot-shutdown server))
    (mgfe-e2e--out "OK")))

(condition-case err
    (progn (mgfe-e2e--main) (kill-emacs 0))
  (error (mgfe-e2e--out (format "ERROR: %s" (error-message-string err)))
         (kill-emacs 1)))
