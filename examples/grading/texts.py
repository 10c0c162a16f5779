"""The grading client's own words, in English and Russian. They describe files and formats only
(what was missing, what could not be read, where to look); every explanation of a mistake and
every number of a problem comes from the service (POST /v1/check and /v1/compare answers) or
from the assignment's own messages."""

TEXTS = {
    "en": {
        "problem": "Problem {id}",
        "image": "Image {id}",
        "correct": "Correct: every part of the answer matches.",
        "not_correct": "Not correct.",
        "lost": "Points lost:",
        "lost_line": "- {points} pt: {message}",
        "entries": "Entries that differ (right value, then yours):",
        "entry": "  - {where}: {expected}, you wrote {got}",
        "more_entries": "  - ... and {n} more",
        "where_matrix": "row {row}, column {col} of the matrix",
        "where_point": "coordinate {axis} of the point",
        "no_answers_file": "No answers.json was submitted.",
        "answers_not_json": "answers.json is not valid JSON ({error}); no answer could be read.",
        "answers_not_object": "answers.json must hold an object {{\"<problem id>\": {{\"matrix\": [...], \"point\": [...]}}}}; it holds {kind}.",
        "no_answer": "answers.json has no answer to problem {id} (expected {{\"{id}\": {{\"matrix\": [...], \"point\": [...]}}}}).",
        "answer_not_object": "The answer to problem {id} must be an object {{\"matrix\": [...], \"point\": [...]}}; it is {kind}.",
        "answer_unknown_keys": "The answer to problem {id} has keys that are not graded: {keys} (only \"matrix\" and \"point\").",
        "part_unreadable": "The {part} of problem {id} could not be read ({reason}), so it was graded as missing.",
        "not_a_list": "it must be a list of numbers or expressions, and it is {kind}",
        "rows_not_lists": "it must be a list of at most {side} rows, each a list of at most {side} entries",
        "entry_kind": "{where} is {kind}, not a number or an expression",
        "entry_too_large": "{where} is not a finite number of at most 15 digits",
        "unreadable_part": "The {part} of problem {id} could not be read, so it was graded as missing:",
        "unreadable_entry": "  - {where} (you wrote {wrote}): {message}",
        "matrix": "matrix",
        "point": "point",
        "no_image": "No image {file} was submitted.",
        "image_unreadable": "Your image {file} could not be compared with the reference:",
        "image_pass": "Matches the reference (largest difference {max_error}, {percent}% of the pixels over the threshold).",
        "image_fail": "Your image does not match the reference: {percent}% of the pixels differ by more than {threshold} (at most {allowed}% may).",
        "image_worst": "The largest difference is {max_error} (on a 0..1 scale) at pixel ({x}, {y}), counted from the top-left corner.",
        "image_diff": "The difference image {name}: red to white pixels are wrong, blue ones differ a little but within tolerance, green ones were accepted as edge aliasing.",
        "image_mismatch": "the image does not match the reference",
        "image_no_mistake": "It matches none of the mistakes this assignment lists for the scene either.",
        "summary": "{score} of {max_score} points.",
        "summary_lost": " Points were lost on: {names}.",
        "kind_array": "a list", "kind_object": "an object", "kind_string": "a string",
        "kind_number": "a number", "kind_null": "null", "kind_boolean": "true/false",
        "sheet_title": "Problems for {student}",
        "sheet_intro": "Answer each problem in answers.json: the 4x4 matrix (rows, column vectors p' = M p) and, where asked, the point. Entries may be numbers or expressions such as \"sqrt(3)/2\", \"cos(pi/3)\", \"sin(60deg)\".",
        "sheet_points": "pt",
        "sheet_images": "Images to submit",
        "sheet_axis": "axis",
    },
    "ru": {
        "problem": "Задача {id}",
        "image": "Изображение {id}",
        "correct": "Верно: все части ответа совпадают.",
        "not_correct": "Неверно.",
        "lost": "Снятые баллы:",
        "lost_line": "- {points} б.: {message}",
        "entries": "Элементы, которые отличаются (верное значение, затем ваше):",
        "entry": "  - {where}: {expected}, у вас {got}",
        "more_entries": "  - ... и ещё {n}",
        "where_matrix": "строка {row}, столбец {col} матрицы",
        "where_point": "координата {axis} точки",
        "no_answers_file": "Файл answers.json не сдан.",
        "answers_not_json": "answers.json — не корректный JSON ({error}); ни один ответ не прочитан.",
        "answers_not_object": "В answers.json должен быть объект {{\"<номер задачи>\": {{\"matrix\": [...], \"point\": [...]}}}}; в нём {kind}.",
        "no_answer": "В answers.json нет ответа на задачу {id} (ожидается {{\"{id}\": {{\"matrix\": [...], \"point\": [...]}}}}).",
        "answer_not_object": "Ответ на задачу {id} должен быть объектом {{\"matrix\": [...], \"point\": [...]}}; это {kind}.",
        "answer_unknown_keys": "В ответе на задачу {id} есть ключи, которые не проверяются: {keys} (только \"matrix\" и \"point\").",
        "part_unreadable": "{part_cap} в задаче {id} не прочитана ({reason}), поэтому засчитана как отсутствующая.",
        "not_a_list": "нужен список чисел или выражений, а это {kind}",
        "rows_not_lists": "нужен список не более чем из {side} строк, каждая — список не более чем из {side} элементов",
        "entry_kind": "{where} — {kind}, а не число и не выражение",
        "entry_too_large": "{where} — не конечное число из не более чем 15 цифр",
        "unreadable_part": "{part_cap} в задаче {id} не прочитана, поэтому засчитана как отсутствующая:",
        "unreadable_entry": "  - {where} (вы написали {wrote}): {message}",
        "matrix": "матрица",
        "point": "точка",
        "no_image": "Изображение {file} не сдано.",
        "image_unreadable": "Ваше изображение {file} не удалось сравнить с эталоном:",
        "image_pass": "Совпадает с эталоном (наибольшее отличие {max_error}, {percent}% пикселей выше порога).",
        "image_fail": "Ваше изображение не совпадает с эталоном: {percent}% пикселей отличаются больше чем на {threshold} (допускается не более {allowed}%).",
        "image_worst": "Наибольшее отличие {max_error} (по шкале 0..1) в пикселе ({x}, {y}), считая от левого верхнего угла.",
        "image_diff": "Изображение разницы {name}: красные и белые пиксели неверны, синие отличаются немного (в пределах допуска), зелёные приняты как ступенчатость на краях.",
        "image_mismatch": "изображение не совпадает с эталоном",
        "image_no_mistake": "Оно не совпадает и ни с одной из ошибок, перечисленных в задании для этой сцены.",
        "summary": "{score} из {max_score} баллов.",
        "summary_lost": " Баллы сняты за: {names}.",
        "kind_array": "список", "kind_object": "объект", "kind_string": "строка",
        "kind_number": "число", "kind_null": "null", "kind_boolean": "true/false",
        "sheet_title": "Задачи для {student}",
        "sheet_intro": "Ответ на каждую задачу запишите в answers.json: матрицу 4x4 (по строкам, векторы-столбцы p' = M p) и, где требуется, точку. Элементы — числа или выражения, например \"sqrt(3)/2\", \"cos(pi/3)\", \"sin(60deg)\".",
        "sheet_points": "б.",
        "sheet_images": "Изображения для сдачи",
        "sheet_axis": "ось",
    },
}


def text(lang, key, **values):
    template = TEXTS.get(lang, TEXTS["en"])[key]
    if "part" in values:
        values.setdefault("part_cap", values["part"][:1].upper() + values["part"][1:])
    return template.format(**values)


def kind_of(value, lang):
    if value is None:
        key = "kind_null"
    elif isinstance(value, bool):
        key = "kind_boolean"
    elif isinstance(value, (int, float)):
        key = "kind_number"
    elif isinstance(value, str):
        key = "kind_string"
    elif isinstance(value, list):
        key = "kind_array"
    else:
        key = "kind_object"
    return TEXTS.get(lang, TEXTS["en"])[key]
